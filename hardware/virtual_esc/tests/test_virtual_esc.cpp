// The virtual ESC's protocol and motor behaviour, driven with frames built by the codec as
// the bridge would send them (no bus needed).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "hil/virtual_esc/virtual_esc.hpp"
#include "tilt_hex_rotor.hpp"

using namespace hil;
using namespace hil::can;

namespace {
constexpr double kRpmPerRadps = 60.0 / (2.0 * std::numbers::pi);
constexpr std::uint8_t kBridge = 10;

using hil::core::testing::tilt_hex_rotor;

core::MotorConfig no_noise() {
  core::MotorConfig m;
  m.noise_std_at_max_speed_radps = 0.0;
  return m;
}

struct Bus {
  std::uint8_t tid_cmd = 0, tid_sync = 0;
  Receiver rx{kBridge};
  Transfer t;
  std::vector<EscStatus> status;
  std::vector<EscStatusExtended> status_ext;
  std::vector<NodeStatus> node_status;
  std::vector<GetNodeInfoResponse> node_info;

  Bus() {
    rx.add_type<EscStatus>();
    rx.add_type<EscStatusExtended>();
    rx.add_type<NodeStatus>();
    rx.add_type<GetNodeInfoResponse>();
  }
  void command(VirtualEsc& esc, double w_radps, std::uint64_t now_us) {
    RPMCommand c;
    c.count = 6;
    c.rpm.fill(0);
    c.rpm[2] = static_cast<std::int32_t>(std::lround(w_radps * kRpmPerRadps));
    TxFrames f;
    ASSERT_EQ(encode_frames(c, make_header<RPMCommand>(kPriorityHigh, kBridge, tid_cmd++), f), TxResult::kOk);
    for (const Frame& fr : f.view()) esc.on_frame(fr, now_us);
  }
  void sync(VirtualEsc& esc, std::uint64_t t_us) {
    GlobalTimeSync s;
    s.previous_transmission_timestamp_usec = t_us;
    TxFrames f;
    ASSERT_EQ(encode_frames(s, make_header<GlobalTimeSync>(kPriorityHigh, kBridge, tid_sync++), f), TxResult::kOk);
    for (const Frame& fr : f.view()) esc.on_frame(fr, t_us);
    collect(esc, t_us);
  }
  void collect(VirtualEsc& esc, std::uint64_t t_us) {
    for (const Frame& fr : esc.outgoing()) {
      if (rx.accept(fr, t_us, t) != RxResult::kTransferComplete) continue;
      if (t.data_type_id == EscStatus::kDataTypeId) {
        EscStatus s;
        ASSERT_TRUE(decode(t.payload_view(), s));
        status.push_back(s);
      } else if (t.data_type_id == EscStatusExtended::kDataTypeId) {
        EscStatusExtended s;
        ASSERT_TRUE(decode(t.payload_view(), s));
        status_ext.push_back(s);
      } else if (t.data_type_id == NodeStatus::kDataTypeId) {
        NodeStatus s;
        ASSERT_TRUE(decode(t.payload_view(), s));
        node_status.push_back(s);
      } else if (t.kind == TransferKind::kResponse) {
        GetNodeInfoResponse s;
        ASSERT_TRUE(decode(t.payload_view(), s));
        node_info.push_back(s);
      }
    }
    esc.clear_outgoing();
  }
};

VirtualEscConfig config() {
  VirtualEscConfig c;
  c.node_id = 22;
  c.esc_index = 2;
  return c;
}
}  // namespace

// The motor follows its command with the 5 ms first-order lag of seed 000 Sec. VII, and the
// ESC reports it in esc.Status at 100 Hz (rpm, esc_index).
TEST(VirtualEsc, FollowsTheCommandAndReportsStatusAt100Hz) {
  VirtualEsc esc(tilt_hex_rotor(), no_noise(), config(), 1);
  Bus bus;
  for (std::uint64_t t = 0; t <= 100'000; t += 2000) {  // 100 ms of 500 Hz ticks
    bus.command(esc, 400.0, t);
    bus.sync(esc, t + 2000);
  }
  ASSERT_GE(bus.status.size(), 10u);
  ASSERT_LE(bus.status.size(), 12u);
  EXPECT_EQ(bus.status.back().esc_index, 2);
  // 100 ms = 20 time constants: at the (10-bit quantised) setpoint.
  const double step = 691.69 / 1023.0;
  EXPECT_NEAR(bus.status.back().rpm / kRpmPerRadps, std::round(400.0 / step) * step, 0.6 / kRpmPerRadps + 1e-9);
  EXPECT_GT(bus.status.back().current_a, 0.0f);
  EXPECT_EQ(bus.node_status.size(), 1u);
  EXPECT_EQ(bus.node_status[0].health, NodeStatus::kHealthOk);
  EXPECT_EQ(esc.status_flags(), 0u);
}

TEST(VirtualEsc, OutputsGoToZero200msAfterTheLastCommand) {
  VirtualEsc esc(tilt_hex_rotor(), no_noise(), config(), 1);
  Bus bus;
  bus.command(esc, 400.0, 0);
  bus.sync(esc, 150'000);
  EXPECT_GT(esc.motor().output_speed_radps(), 300.0);
  EXPECT_EQ(esc.status_flags() & esc_flags::kCommandTimeout, 0u);
  bus.sync(esc, 300'000);
  EXPECT_TRUE(esc.status_flags() & esc_flags::kCommandTimeout);
  EXPECT_LT(esc.motor().output_speed_radps(), 1.0);  // 100 ms = 20 time constants after 200 ms
  bus.sync(esc, 1'200'000);                          // NodeStatus is 1 Hz
  EXPECT_EQ(bus.node_status.back().health, NodeStatus::kHealthWarning);
}

TEST(VirtualEsc, FailedMotorRaisesTheFlagAndHealthCritical) {
  VirtualEsc esc(tilt_hex_rotor(), no_noise(), config(), 1);
  Bus bus;
  for (std::uint64_t t = 0; t < 1'000'000; t += 2000) {
    bus.command(esc, 400.0, t);
    if (t == 500'000) esc.motor().fail();
    bus.sync(esc, t + 2000);
  }
  EXPECT_TRUE(bus.status_ext.back().status_flags & esc_flags::kMotorFailed);
  // Thrust halves every 0.1 s: after 0.5 s, u = w^2 is 1/32 of its value.
  EXPECT_NEAR(std::pow(bus.status.back().rpm / kRpmPerRadps / 400.0, 2), 1.0 / 32.0, 0.01);
  bus.sync(esc, 1'100'000);  // NodeStatus is 1 Hz
  EXPECT_EQ(bus.node_status.back().health, NodeStatus::kHealthCritical);
}

TEST(VirtualEsc, AnswersGetNodeInfo) {
  VirtualEsc esc(tilt_hex_rotor(), no_noise(), config(), 1);
  Bus bus;
  TxFrames f;
  ASSERT_EQ(encode_frames(GetNodeInfoRequest{}, make_header<GetNodeInfoRequest>(kPriorityLow, kBridge, 7, 22), f), TxResult::kOk);
  for (const Frame& fr : f.view()) esc.on_frame(fr, 0);
  bus.collect(esc, 0);
  ASSERT_EQ(bus.node_info.size(), 1u);
  EXPECT_EQ(bus.node_info[0].name_view(), "org.hil.virtual_esc");
}

TEST(VirtualEsc, ForeignAndMalformedFramesAreCountedNotObeyed) {
  VirtualEsc esc(tilt_hex_rotor(), no_noise(), config(), 1);
  Frame junk;
  junk.id = (16u << 24) | (1000u << 8) | 55u;  // unknown message type
  junk.len = 1;
  junk.data[0] = 0xC0;
  esc.on_frame(junk, 0);
  Frame no_tail;
  no_tail.id = (16u << 24) | (1031u << 8) | kBridge;
  no_tail.len = 0;
  esc.on_frame(no_tail, 0);
  EXPECT_EQ(esc.rx_counters().unknown_type, 1u);
  EXPECT_EQ(esc.rx_counters().missing_tail, 1u);
  esc.advance_to(10'000);
  EXPECT_EQ(esc.motor().output_speed_radps(), 0.0);
}

// In lockstep the bridge waits for each due Status; everything else the ESC says must be on
// the bus by then, or what the bridge reports would depend on process scheduling. So every
// frame goes out at the Status period's grid (10 ms; the first at the first sync), with the Status transfer last, and a
// failure flag raised between two grid points is reported at the next one.
namespace {
// The time (us) the ESC first reports MOTOR_FAILED for a failure at fail_at_us, checking on
// the way that every frame is on the Status grid with the Status last.
std::uint64_t first_failed_report_us(std::uint64_t fail_at_us) {
  VirtualEsc esc(tilt_hex_rotor(), no_noise(), config(), 1);
  EXPECT_TRUE(esc.schedule({fail_at_us, {hil::core::MotorFaultKind::kFail}}));
  Bus bus;
  Receiver rx{kBridge};
  rx.add_type<EscStatus>();
  rx.add_type<EscStatusExtended>();
  rx.add_type<NodeStatus>();
  Transfer t;
  std::uint64_t failed_at = 0;
  for (std::uint64_t tick = 0; tick < 100; ++tick) {  // 200 ms of 2 ms ticks
    const std::uint64_t t_end = (tick + 1) * 2000;
    bus.command(esc, 400.0, tick * 2000);
    esc.clear_outgoing();  // the command's own effects (none are sent)
    GlobalTimeSync s;
    s.previous_transmission_timestamp_usec = t_end;
    TxFrames f;
    EXPECT_EQ(encode_frames(s, make_header<GlobalTimeSync>(kPriorityHigh, kBridge, static_cast<std::uint8_t>(tick & 31)), f),
              TxResult::kOk);
    for (const Frame& fr : f.view()) esc.on_frame(fr, t_end);
    const auto out = esc.outgoing();
    if (t_end % 10'000 != 0 && tick > 0) {  // (the first Status goes out at the first sync)
      EXPECT_TRUE(out.empty()) << "frames at t = " << t_end << " us, off the 10 ms grid";
      continue;
    }
    EXPECT_FALSE(out.empty()) << "no Status at t = " << t_end;
    int last_type = -1;
    for (const Frame& fr : out) {
      if (rx.accept(fr, t_end, t) != RxResult::kTransferComplete) continue;
      last_type = t.data_type_id;
      if (t.data_type_id == EscStatusExtended::kDataTypeId) {
        EscStatusExtended x;
        EXPECT_TRUE(decode(t.payload_view(), x));
        if ((x.status_flags & esc_flags::kMotorFailed) && failed_at == 0) failed_at = t_end;
      }
    }
    EXPECT_EQ(last_type, EscStatus::kDataTypeId) << "at t = " << t_end;
    esc.clear_outgoing();
  }
  return failed_at;
}
}  // namespace

TEST(VirtualEsc, EverythingGoesOutOnTheStatusGridWithTheStatusLast) {
  // A failure between two grid points goes out at the next one; one on a grid point at once
  // (the fault acts before the telemetry of its time, as in the SIL plant).
  EXPECT_EQ(first_failed_report_us(24'000), 30'000u);
  EXPECT_EQ(first_failed_report_us(20'000), 20'000u);
}

// The motor wiring to the plant: the propeller's effective speed at the end of each physics
// substep (2 kHz), compared with the motor model stepped by hand with the same seed.
TEST(VirtualEsc, MotorSubstepsAreTheEffectiveSpeedsOfTheMotorAtThePhysicsRate) {
  const core::MotorConfig mc;  // with noise
  VirtualEsc esc(tilt_hex_rotor(), mc, config(), 42);
  core::MotorModel ref(tilt_hex_rotor(), mc);
  std::mt19937_64 rng(42);
  Bus bus;
  bus.command(esc, 400.0, 0);
  ref.command(std::round(400.0 * kRpmPerRadps) / kRpmPerRadps);  // what the int rpm carries
  esc.clear_motor_substeps();
  bus.sync(esc, 2000);
  ASSERT_EQ(esc.motor_substeps().size(), 4u);
  for (int k = 0; k < 4; ++k) {
    ref.step(0.0005, &rng);
    EXPECT_DOUBLE_EQ(esc.motor_substeps()[static_cast<size_t>(k)], ref.effective_speed_radps()) << k;
  }
  // A degraded rotor: the plant must feel the thrust loss (u = efficiency * w^2).
  esc.clear_motor_substeps();
  esc.motor().degrade(0.25);
  ref.degrade(0.25);
  bus.command(esc, 400.0, 2000);
  bus.sync(esc, 4000);
  ASSERT_EQ(esc.motor_substeps().size(), 4u);
  for (int k = 0; k < 4; ++k) {
    ref.step(0.0005, &rng);
    EXPECT_DOUBLE_EQ(esc.motor_substeps()[static_cast<size_t>(k)], 0.5 * ref.output_speed_radps()) << k;
  }
}
