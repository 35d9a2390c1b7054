// esc.Status.error_count counts the ESC's own errors only (DSDL uavcan.equipment.esc.Status;
// ArduPilot shows it as the ESC's error rate), and a real-time ESC takes no clock from a
// GlobalTimeSync. Frames are built with the codec as the bridge and other nodes send them.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "hil/can/priorities.hpp"
#include "hil/virtual_esc/virtual_esc.hpp"
#include "tilt_hex_rotor.hpp"

using namespace hil;
using namespace hil::can;

namespace {
constexpr std::uint8_t kBridge = 10;
constexpr double kRpmPerRadps = 60.0 / (2.0 * std::numbers::pi);

using hil::core::testing::tilt_hex_rotor;

VirtualEscConfig esc_config(bool lockstep = true) {
  VirtualEscConfig c;
  c.node_id = 22;
  c.esc_index = 2;
  c.lockstep = lockstep;
  return c;
}

struct Sender {
  std::uint8_t tid_cmd = 0, tid_sync = 0, tid_ns = 0, tid_info = 0;
  TxFrames command(double w_radps, int rotors = 6) {
    RPMCommand c;
    c.count = static_cast<std::uint8_t>(rotors);
    c.rpm.fill(static_cast<std::int32_t>(std::lround(w_radps * kRpmPerRadps)));
    TxFrames f;
    EXPECT_EQ(encode_frames(c, make_header<RPMCommand>(priority::kEscCommand, kBridge, tid_cmd++), f), TxResult::kOk);
    return f;
  }
  TxFrames sync(std::uint64_t t_us) {
    GlobalTimeSync s;
    s.previous_transmission_timestamp_usec = t_us;
    TxFrames f;
    EXPECT_EQ(encode_frames(s, make_header<GlobalTimeSync>(priority::kLockstepTimeSync, kBridge, tid_sync++), f), TxResult::kOk);
    return f;
  }
  TxFrames node_status() {
    NodeStatus n;
    TxFrames f;
    EXPECT_EQ(encode_frames(n, make_header<NodeStatus>(priority::kNodeStatus, kBridge, tid_ns++), f), TxResult::kOk);
    return f;
  }
  TxFrames node_info_request(std::uint8_t to) {
    TxFrames f;
    EXPECT_EQ(encode_frames(GetNodeInfoRequest{},
                            make_header<GetNodeInfoRequest>(priority::kNodeInfoRequest, kBridge, tid_info++, to), f),
              TxResult::kOk);
    return f;
  }
};

void deliver(VirtualEsc& esc, const TxFrames& f, std::uint64_t t_us) {
  for (const Frame& fr : f.view()) esc.on_frame(fr, t_us);
}

// The error_count of the ESC's Status frames (the last one sent).
std::vector<std::uint32_t> reported_error_counts(VirtualEsc& esc) {
  Receiver rx(kBridge);
  rx.add_type<EscStatus>();
  Transfer t;
  std::vector<std::uint32_t> out;
  for (const Frame& f : esc.outgoing()) {
    if (rx.accept(f, 0, t) != RxResult::kTransferComplete) continue;
    EscStatus s;
    EXPECT_TRUE(decode(t.payload_view(), s));
    out.push_back(s.error_count);
  }
  esc.clear_outgoing();
  return out;
}

// The bus of a fault-free run as this ESC hears it: discovery requests to every ESC (five of
// them for other nodes), the bridge's NodeStatus (a type an ESC ignores), a foreign node's
// message, commands and the lockstep time sync every 2 ms.
void fault_free_second(VirtualEsc& esc, Sender& s, std::vector<std::uint32_t>& counts) {
  for (std::uint8_t id = 20; id < 26; ++id) deliver(esc, s.node_info_request(id), 0);
  Frame foreign;
  foreign.id = make_message_can_id(16, 1000, 99);
  foreign.len = 1;
  foreign.data[0] = 0xC0;
  esc.on_frame(foreign, 0);
  for (std::uint64_t t = 0; t < 1'000'000; t += 2000) {
    deliver(esc, s.command(400.0), t);
    deliver(esc, s.sync(t + 2000), t);
    if (t % 1'000'000 == 0) deliver(esc, s.node_status(), t);
    for (std::uint32_t c : reported_error_counts(esc)) counts.push_back(c);
  }
}
}  // namespace

TEST(EscErrorCount, ZeroOnAFaultFreeBus) {
  VirtualEsc esc(tilt_hex_rotor(), core::MotorConfig{}, esc_config(), 1);
  Sender s;
  std::vector<std::uint32_t> counts;
  fault_free_second(esc, s, counts);
  ASSERT_GE(counts.size(), 99u);
  for (std::uint32_t c : counts) EXPECT_EQ(c, 0u);
  EXPECT_EQ(esc.error_count(), 0u);
  // What it ignored was counted, as ignored.
  EXPECT_EQ(esc.rx_counters().not_for_us, 5u);
  EXPECT_GE(esc.rx_counters().unknown_type, 2u);
  EXPECT_EQ(esc.rx_counters().errors(), 0u);
}

// Each real error counts once: a transfer with a bad CRC, a frame with the wrong toggle (its
// transfer then abandoned by the next one), a continuation without its start, a reverse
// command, a payload that does not decode.
TEST(EscErrorCount, CountsTheEscsOwnErrors) {
  VirtualEsc esc(tilt_hex_rotor(), core::MotorConfig{}, esc_config(), 1);
  Sender s;
  deliver(esc, s.command(400.0), 0);  // heard: from here a missing start is an error
  ASSERT_EQ(esc.error_count(), 0u);

  TxFrames bad_crc = s.command(400.0);
  ASSERT_EQ(bad_crc.count, 3u);
  bad_crc.frames[1].data[0] ^= 0x01;
  deliver(esc, bad_crc, 10);
  EXPECT_EQ(esc.rx_counters().bad_crc, 1u);
  EXPECT_EQ(esc.error_count(), 1u);

  TxFrames toggled = s.command(400.0);
  toggled.frames[1].data[toggled.frames[1].len - 1] ^= 0x20;  // as the drill's CAN corruption does
  esc.on_frame(toggled.frames[0], 20);
  esc.on_frame(toggled.frames[1], 20);  // wrong toggle
  EXPECT_EQ(esc.error_count(), 2u);
  deliver(esc, s.command(400.0), 30);  // its start abandons the broken transfer
  EXPECT_EQ(esc.rx_counters().transfers_abandoned, 1u);
  EXPECT_EQ(esc.error_count(), 3u);

  TxFrames orphan = s.command(400.0);
  esc.on_frame(orphan.frames[2], 40);  // missing start
  EXPECT_EQ(esc.error_count(), 4u);

  deliver(esc, s.command(-100.0), 50);  // reverse: invalid for this ESC
  EXPECT_EQ(esc.invalid_commands(), 1u);
  EXPECT_EQ(esc.error_count(), 5u);

  // An RPMCommand whose payload does not decode: 2 bytes hold no int18.
  const std::uint8_t two[] = {0x12, 0x34};
  TxFrames malformed;
  ASSERT_EQ(build_frames(make_header<RPMCommand>(priority::kEscCommand, kBridge, 9), two, malformed), TxResult::kOk);
  deliver(esc, malformed, 60);
  EXPECT_EQ(esc.error_count(), 6u);

  // Not errors: another node's service, a type it ignores, a command for fewer ESCs.
  deliver(esc, s.node_info_request(21), 70);
  deliver(esc, s.node_status(), 70);
  deliver(esc, s.command(400.0, /*rotors=*/2), 70);
  EXPECT_EQ(esc.error_count(), 6u);

  // The Status carries it.
  deliver(esc, s.sync(20'000), 80);
  const auto counts = reported_error_counts(esc);
  ASSERT_FALSE(counts.empty());
  EXPECT_EQ(counts.back(), 6u);
}

// An ESC that starts listening in the middle of a transfer sees its tail without a start:
// that is not an error of the ESC (a restarted ESC joins a running bus).
TEST(EscErrorCount, TheTailOfATransferBeforeTheFirstIsNoError) {
  VirtualEsc esc(tilt_hex_rotor(), core::MotorConfig{}, esc_config(), 1);
  Sender s;
  const TxFrames cmd = s.command(400.0);
  esc.on_frame(cmd.frames[1], 0);
  esc.on_frame(cmd.frames[2], 0);
  EXPECT_EQ(esc.rx_counters().missing_start, 2u);
  EXPECT_EQ(esc.error_count(), 0u);
  deliver(esc, s.command(400.0), 10);
  esc.on_frame(s.command(400.0).frames[2], 20);
  EXPECT_EQ(esc.error_count(), 1u);
}

// In real time a GlobalTimeSync is a real master's message (UTC of its previous transmission):
// the ESC runs on its own monotonic clock and does not jump to it, restarted or not.
TEST(EscRealTime, TimeSyncIsNoClock) {
  for (bool restarted : {false, true}) {
    VirtualEsc esc(tilt_hex_rotor(), core::MotorConfig{}, esc_config(/*lockstep=*/false), 1);
    if (restarted) esc.join_at_first_sync();
    Sender s;
    esc.advance_to(5000);
    deliver(esc, s.command(400.0), 5000);
    deliver(esc, s.sync(0), 5000);                         // the first sync of a master
    deliver(esc, s.sync(1'765'000'000'000'000ull), 6000);  // then a UTC time
    EXPECT_EQ(esc.time_us(), 5000u) << restarted;
    EXPECT_EQ(esc.last_sync_us(), 0u) << restarted;
    EXPECT_EQ(esc.time_syncs_ignored(), 2u) << restarted;
    esc.advance_to(50'000);  // its own clock
    EXPECT_EQ(esc.time_us(), 50'000u);
    EXPECT_GT(esc.motor().output_speed_radps(), 300.0);
    EXPECT_EQ(esc.error_count(), 0u);
  }
  // The same frames in lockstep do move the clock.
  VirtualEsc lockstep(tilt_hex_rotor(), core::MotorConfig{}, esc_config(), 1);
  Sender s;
  deliver(lockstep, s.sync(20'000), 0);
  EXPECT_EQ(lockstep.time_us(), 20'000u);
}

// The ESC sends Status and StatusExtended at AP_Periph's priority (LOW, 24), NodeStatus at
// the lowest (31) and a response at its request's priority.
TEST(EscPriorities, FollowCommonPractice) {
  VirtualEsc esc(tilt_hex_rotor(), core::MotorConfig{}, esc_config(), 1);
  Sender s;
  deliver(esc, s.command(400.0), 0);
  deliver(esc, s.sync(2000), 0);
  TxFrames req;
  ASSERT_EQ(encode_frames(GetNodeInfoRequest{}, make_header<GetNodeInfoRequest>(13, kBridge, 4, 22), req), TxResult::kOk);
  deliver(esc, req, 2000);
  bool status = false, ext = false, node_status = false, response = false;
  for (const Frame& f : esc.outgoing()) {
    const CanIdFields id = parse_can_id(f.id);
    if (id.kind == TransferKind::kResponse) {
      EXPECT_EQ(id.priority, 13);
      response = true;
    } else if (id.data_type_id == EscStatus::kDataTypeId) {
      EXPECT_EQ(id.priority, 24);
      status = true;
    } else if (id.data_type_id == EscStatusExtended::kDataTypeId) {
      EXPECT_EQ(id.priority, 24);
      ext = true;
    } else if (id.data_type_id == NodeStatus::kDataTypeId) {
      EXPECT_EQ(id.priority, 31);
      node_status = true;
    }
  }
  EXPECT_TRUE(status && ext && node_status && response);
}
