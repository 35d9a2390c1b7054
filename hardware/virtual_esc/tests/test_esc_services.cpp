// The virtual ESC as any DroneCAN master or tool uses it (issue 27), in-process: GetNodeInfo,
// param.GetSet / ExecuteOpcode and RestartNode answered to any node, commands from any node
// (or an allow-list), as the DSDL (can_bridge/codec/dsdl/uavcan/protocol/) defines them.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <optional>
#include <vector>

#include "hil/virtual_esc/virtual_esc.hpp"
#include "tilt_hex_rotor.hpp"

using namespace hil;
using namespace hil::can;

namespace {
constexpr std::uint8_t kTool = 100;  // a DroneCAN GUI tool or pydronecan script
constexpr std::uint8_t kEsc = 22;

// A second node on the bus: sends requests and commands to the ESC, takes its answers.
struct Tool {
  std::uint8_t node_id = kTool;
  std::uint8_t tid = 0;
  Receiver rx{0};
  Transfer t;
  std::vector<Transfer> got;  // every transfer of the ESC since the last clear
  Tool() {
    rx.add_type<GetNodeInfoResponse>();
    rx.add_type<ParamGetSetResponse>();
    rx.add_type<ParamExecuteOpcodeResponse>();
    rx.add_type<RestartNodeResponse>();
    rx.add_type<NodeStatus>();
    rx.add_type<EscStatus>();
    rx.add_type<EscStatusExtended>();
  }
  template <typename T>
  void send(VirtualEsc& esc, const T& msg, std::uint64_t now_us, std::uint8_t dst = kEsc) {
    TxFrames f;
    ASSERT_EQ(encode_frames(msg, make_header<T>(kPriorityMedium, node_id, tid++, dst), f), TxResult::kOk);
    for (const Frame& fr : f.view()) esc.on_frame(fr, now_us);
    collect(esc);
  }
  void collect(VirtualEsc& esc) {
    for (const Frame& fr : esc.outgoing()) {
      if (rx.accept(fr, 0, t) == RxResult::kTransferComplete) got.push_back(t);
    }
    esc.clear_outgoing();
  }
  // The last response of type T addressed to this node.
  template <typename T>
  std::optional<T> response() const {
    for (auto it = got.rbegin(); it != got.rend(); ++it) {
      if (it->kind == TransferKind::kResponse && it->data_type_id == T::kDataTypeId && it->destination_node_id == node_id) {
        T out{};
        EXPECT_TRUE(decode(it->payload_view(), out));
        return out;
      }
    }
    return std::nullopt;
  }
  std::vector<NodeStatus> node_status() const {
    std::vector<NodeStatus> v;
    for (const Transfer& x : got) {
      NodeStatus s;
      if (x.kind == TransferKind::kMessage && x.data_type_id == NodeStatus::kDataTypeId && decode(x.payload_view(), s)) v.push_back(s);
    }
    return v;
  }
  ParamGetSetResponse get(VirtualEsc& esc, std::uint16_t index) {
    ParamGetSetRequest r;
    r.index = index;
    send(esc, r, esc.time_us());
    return response<ParamGetSetResponse>().value_or(ParamGetSetResponse{});
  }
  ParamGetSetResponse set(VirtualEsc& esc, std::string_view name, const ParamValue& v) {
    ParamGetSetRequest r;
    r.name.set(name);
    r.value = v;
    send(esc, r, esc.time_us());
    return response<ParamGetSetResponse>().value_or(ParamGetSetResponse{});
  }
  void rpm(VirtualEsc& esc, std::int32_t rpm_value) {
    RPMCommand c;
    c.count = 6;
    c.rpm[2] = rpm_value;
    send(esc, c, esc.time_us(), 0);
  }
};

ParamValue integer(std::int64_t v) { return ParamValue::integer(v); }
ParamValue real(float v) { return ParamValue::real(v); }

VirtualEsc make_esc(VirtualEscConfig c = {}) {
  c.node_id = kEsc;
  c.esc_index = 2;
  c.lockstep = false;  // the ESC's own clock: advance_to
  c.unique_id = {1, 2, 3};
  core::MotorConfig m;
  m.noise_std_at_max_speed_radps = 0.0;
  return VirtualEsc(core::testing::tilt_hex_rotor(), m, c, 1);
}

double rpm_to_radps(double rpm) { return rpm * 2.0 * std::numbers::pi / 60.0; }
}  // namespace

TEST(EscServices, AnswersGetNodeInfoToAnyNodeWithItsUniqueId) {
  VirtualEsc esc = make_esc();
  Tool tool;
  esc.advance_to(3'500'000);
  tool.send(esc, GetNodeInfoRequest{}, esc.time_us());
  const auto info = tool.response<GetNodeInfoResponse>();
  ASSERT_TRUE(info.has_value());
  EXPECT_EQ(info->name_view(), "org.hil.virtual_esc");
  EXPECT_EQ(info->status.uptime_sec, 3u);
  EXPECT_EQ(info->hardware_version.unique_id[0], 1);
  EXPECT_EQ(info->hardware_version.unique_id[2], 3);
  EXPECT_EQ(info->status.mode, NodeStatus::kModeOperational);
}

TEST(EscServices, ObeysAnyNodeByDefaultAndOnlyTheAllowedOnesWithAnAllowList) {
  VirtualEsc any = make_esc();
  Tool tool;
  tool.rpm(any, 3000);
  any.advance_to(200'000);  // 40 motor time constants
  EXPECT_NEAR(any.motor().output_speed_radps(), any.motor().setpoint_for(rpm_to_radps(3000)), 1e-6);
  EXPECT_EQ(any.commands_rejected(), 0u);

  VirtualEscConfig c;
  c.command_sources.set(10);  // only the bridge
  VirtualEsc allow = make_esc(c);
  tool.rpm(allow, 3000);
  allow.advance_to(200'000);
  EXPECT_EQ(allow.motor().output_speed_radps(), 0.0);
  EXPECT_EQ(allow.commands_rejected(), 1u);
  EXPECT_EQ(allow.last_rejected_source(), kTool);
}

TEST(EscServices, ListsItsParametersByIndexUntilTheEmptyAnswer) {
  VirtualEsc esc = make_esc();
  Tool tool;
  std::vector<std::string> names;
  for (std::uint16_t i = 0; i < 100; ++i) {
    const ParamGetSetResponse r = tool.get(esc, i);
    if (r.name.length == 0) {  // DSDL: an empty name (and value) means no such parameter
      EXPECT_EQ(r.value.tag, ParamValue::Tag::kEmpty);
      break;
    }
    names.emplace_back(r.name.view());
  }
  EXPECT_EQ(names, (std::vector<std::string>{"esc_index", "node_id", "command_timeout_ms", "status_rate_hz",
                                              "status_extended_rate_hz"}));
  const ParamGetSetResponse timeout = tool.get(esc, 2);
  EXPECT_EQ(timeout.value.tag, ParamValue::Tag::kInteger);
  EXPECT_EQ(timeout.value.integer_value, 200);  // AP_Periph's 200 ms
  EXPECT_EQ(timeout.default_value.integer_value, 200);
  EXPECT_EQ(timeout.min_value.tag, ParamNumericValue::Tag::kInteger);
  const ParamGetSetResponse rate = tool.get(esc, 3);
  EXPECT_EQ(rate.value.tag, ParamValue::Tag::kReal);
  EXPECT_EQ(rate.value.real_value, 100.0f);
}

TEST(EscServices, ASetTakesEffectAtOnceAndABadValueGetsTheActualValueBack) {
  VirtualEsc esc = make_esc();
  Tool tool;
  // The command timeout to 50 ms: the output goes to zero 50 ms after the last command.
  const ParamGetSetResponse r = tool.set(esc, "command_timeout_ms", integer(50));
  EXPECT_EQ(r.value.integer_value, 50);
  EXPECT_EQ(r.name.view(), "command_timeout_ms");
  tool.rpm(esc, 3000);
  esc.advance_to(45'000);
  EXPECT_GT(esc.motor().state().setpoint_radps, 0.0);
  esc.advance_to(55'000);
  EXPECT_EQ(esc.motor().state().setpoint_radps, 0.0);
  EXPECT_EQ(esc.last_service_event().kind, VirtualEsc::ServiceEvent::Kind::kParamSet);

  // Out of range, and a real for an integer: refused, the response carries the value in force.
  EXPECT_EQ(tool.set(esc, "command_timeout_ms", integer(5)).value.integer_value, 50);
  EXPECT_EQ(esc.last_service_event().kind, VirtualEsc::ServiceEvent::Kind::kParamRejected);
  EXPECT_EQ(tool.set(esc, "node_id", real(30.5f)).value.integer_value, kEsc);
  EXPECT_EQ(tool.set(esc, "no_such_parameter", integer(1)).name.length, 0);
  // A rate takes a real, or an integer.
  EXPECT_EQ(tool.set(esc, "status_rate_hz", integer(50)).value.real_value, 50.0f);
  EXPECT_EQ(esc.params()[std::size_t(EscParam::kStatusRateHz)], 50.0);
}

TEST(EscServices, StatusRateParameterChangesTheStatusPeriod) {
  VirtualEsc esc = make_esc();
  Tool tool;
  tool.set(esc, "status_rate_hz", real(50.0f));
  tool.got.clear();
  for (std::uint64_t t = 0; t <= 1'000'000; t += 1000) {
    esc.advance_to(t);
    tool.collect(esc);
  }
  int status = 0;
  for (const Transfer& x : tool.got) status += x.data_type_id == EscStatus::kDataTypeId;
  EXPECT_NEAR(status, 50, 1);
}

TEST(EscServices, ANewNodeIdAnswersAtTheNewIdAfterTheResponseAtTheOld) {
  VirtualEsc esc = make_esc();
  Tool tool;
  const ParamGetSetResponse r = tool.set(esc, "node_id", integer(40));
  EXPECT_EQ(r.value.integer_value, 40);
  EXPECT_EQ(tool.got.back().source_node_id, kEsc);  // the response to the set: from the id it was asked at
  EXPECT_EQ(esc.node_id(), 40);
  tool.got.clear();
  tool.send(esc, GetNodeInfoRequest{}, esc.time_us(), kEsc);  // the old id: nobody there
  EXPECT_FALSE(tool.response<GetNodeInfoResponse>().has_value());
  tool.send(esc, GetNodeInfoRequest{}, esc.time_us(), 40);
  ASSERT_TRUE(tool.response<GetNodeInfoResponse>().has_value());
  EXPECT_EQ(tool.got.back().source_node_id, 40);
}

TEST(EscServices, SaveEraseAndRestartNode) {
  VirtualEsc esc = make_esc();
  Tool tool;
  tool.set(esc, "command_timeout_ms", integer(300));
  tool.send(esc, ParamExecuteOpcodeRequest{ParamExecuteOpcodeRequest::kOpcodeSave, 0}, esc.time_us());
  EXPECT_TRUE(tool.response<ParamExecuteOpcodeResponse>()->ok);
  tool.set(esc, "command_timeout_ms", integer(400));  // not saved
  tool.send(esc, ParamExecuteOpcodeRequest{7, 0}, esc.time_us());  // no such opcode
  EXPECT_FALSE(tool.response<ParamExecuteOpcodeResponse>()->ok);

  esc.advance_to(2'300'000);
  tool.rpm(esc, 3000);
  esc.advance_to(2'350'000);
  ASSERT_GT(esc.motor().output_speed_radps(), 100.0);
  tool.got.clear();
  tool.send(esc, RestartNodeRequest{0x1234}, esc.time_us());  // wrong magic: DSDL says reject
  EXPECT_FALSE(tool.response<RestartNodeResponse>()->ok);
  EXPECT_EQ(esc.restarts(), 0u);
  tool.send(esc, RestartNodeRequest{RestartNodeRequest::kMagicNumber}, esc.time_us());
  EXPECT_TRUE(tool.response<RestartNodeResponse>()->ok);
  EXPECT_EQ(esc.restarts(), 1u);
  EXPECT_EQ(esc.params()[std::size_t(EscParam::kCommandTimeoutMs)], 300.0);  // the saved value

  // Motor stopped, commands ignored while it initialises, uptime from 0, INITIALIZATION then
  // OPERATIONAL.
  tool.rpm(esc, 3000);
  for (std::uint64_t t = esc.time_us(); t <= 2'350'000 + kRestartInitialization_us + 20'000; t += 1000) {
    esc.advance_to(t);
    tool.collect(esc);
    if (t == 2'350'000 + 300'000) {
      EXPECT_LT(esc.motor().output_speed_radps(), 1.0);
    }
  }
  EXPECT_EQ(esc.commands_while_initializing(), 1u);
  const std::vector<NodeStatus> ns = tool.node_status();
  ASSERT_GE(ns.size(), 2u);
  EXPECT_EQ(ns.front().mode, NodeStatus::kModeInitialization);
  EXPECT_EQ(ns.front().uptime_sec, 0u);
  EXPECT_EQ(ns.back().mode, NodeStatus::kModeOperational);
  tool.rpm(esc, 3000);
  esc.advance_to(esc.time_us() + 100'000);
  EXPECT_GT(esc.motor().output_speed_radps(), 100.0);

  // ERASE: the defaults at the next restart.
  tool.send(esc, ParamExecuteOpcodeRequest{ParamExecuteOpcodeRequest::kOpcodeErase, 0}, esc.time_us());
  EXPECT_EQ(esc.params()[std::size_t(EscParam::kCommandTimeoutMs)], 300.0);
  tool.send(esc, RestartNodeRequest{RestartNodeRequest::kMagicNumber}, esc.time_us());
  EXPECT_EQ(esc.params()[std::size_t(EscParam::kCommandTimeoutMs)], 200.0);
}
