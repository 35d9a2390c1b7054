// The bridge and six virtual ESCs on the in-memory CAN bus, with the endpoints set up as
// the processes set up their sockets (the bridge receives its own frames back; each ESC's
// filter passes the bridge's frames only) and the drills' fault link between the bridge's
// codec and its endpoint: what the lockstep wait relies on, in one process, in milliseconds.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <memory>
#include <vector>

#include "hil/can/bridge.hpp"
#include "hil/can/can_fault_link.hpp"
#include "hil/can/frame_recorder.hpp"
#include "hil/can/memory_can_bus.hpp"
#include "hil/virtual_esc/virtual_esc.hpp"
#include "tilt_hex_rotor.hpp"

using namespace hil;
using namespace hil::can;

namespace {

constexpr std::uint8_t kBridgeNode = 10;
constexpr std::uint64_t kTickUs = 2000;

using hil::core::testing::tilt_hex_rotor;

MemoryCanEndpointOptions bridge_options() {
  MemoryCanEndpointOptions o;
  o.receive_own_messages = true;  // as hil-can-bridge: the bus once, in bus order
  return o;
}

MemoryCanEndpointOptions esc_options() {
  MemoryCanEndpointOptions o;
  o.filters = {Filter{kBridgeNode, 0x7F, true}};  // as hil-virtual-esc
  return o;
}

struct BusRig {
  std::uint64_t now_us = 0;
  MemoryCanBus bus{[this] { return now_us; }};
  Bridge bridge{config()};
  MemoryCanEndpoint bridge_end{bus, bridge_options()};
  CanFaultLink faults{7, ids()};
  FrameRecorder recorder;
  std::vector<std::unique_ptr<VirtualEsc>> escs;
  std::vector<std::unique_ptr<MemoryCanEndpoint>> esc_ends;
  // An independent listener: every frame, no faults, its own receiver for the Status.
  MemoryCanEndpoint tap{bus};
  Receiver tap_rx{0};
  std::array<std::uint64_t, 6> status_sent{};
  std::vector<std::uint32_t> tap_order, bridge_order;

  BusRig() {
    core::MotorConfig m;
    m.noise_std_at_max_speed_radps = 0.0;
    for (std::uint8_t i = 0; i < 6; ++i) {
      VirtualEscConfig c;
      c.node_id = static_cast<std::uint8_t>(20 + i);
      c.esc_index = i;
      escs.push_back(std::make_unique<VirtualEsc>(tilt_hex_rotor(), m, c, i + 1));
      esc_ends.push_back(std::make_unique<MemoryCanEndpoint>(bus, esc_options()));
    }
    tap_rx.add_type<EscStatus>();
  }
  static std::vector<std::uint8_t> ids() { return {20, 21, 22, 23, 24, 25}; }
  static BridgeConfig config() {
    BridgeConfig c;
    c.node_id = kBridgeNode;
    c.esc_node_ids = ids();
    c.max_speed_radps.assign(6, 691.69);
    return c;
  }
  // Each ESC takes what the bus brought it and answers (as its process loop does).
  void run_escs() {
    for (std::size_t i = 0; i < escs.size(); ++i) {
      Frame f;
      while (esc_ends[i]->receive(f, 0)) {
        if (f.extended) escs[i]->on_frame(f, escs[i]->time_us());
      }
      for (const Frame& out : escs[i]->outgoing()) esc_ends[i]->send(out);
      escs[i]->clear_outgoing();
    }
  }
  // The bridge's receive path (bridge_node.cpp's pump): record, own echo, faults, logic.
  void pump(std::uint64_t t_us) {
    Frame f;
    while (bridge_end.receive(f, 0)) {
      bridge_order.push_back(f.id);
      recorder.record(f);
      if (f.own) {
        bridge.on_own_frame(f, f.timestamp_us);
        continue;
      }
      if (faults.receive(f)) bridge.on_frame(f, t_us);
    }
    Transfer t;
    while (tap.receive(f, 0)) {
      tap_order.push_back(f.id);
      if (tap_rx.accept(f, t_us, t) == RxResult::kTransferComplete) ++status_sent[t.source_node_id - 20];
    }
  }
  // One lockstep tick: the command through the fault link, the time sync around it.
  void tick(const std::vector<double>& w, std::uint64_t t_us) {
    now_us = t_us;
    TxFrames cmd, sync;
    bridge.command(w, cmd);
    faults.send(cmd.view(), t_us, bridge_end);
    faults.release_due(t_us, bridge_end);
    bridge.time_sync(t_us + kTickUs, sync);
    for (const Frame& f : sync.view()) bridge_end.send(f);
    run_escs();
    pump(t_us + kTickUs);
    bridge.update(t_us + kTickUs);
  }
};

}  // namespace

TEST(BridgeOnBus, TelemetryFollowsTheCommandsAndTheBridgeSeesTheBusOnceInBusOrder) {
  BusRig rig;
  const std::vector<double> w = {300, 350, 400, 450, 500, 550};
  for (std::uint64_t t = 0; t < 200'000; t += kTickUs) rig.tick(w, t);
  for (std::size_t i = 0; i < 6; ++i) {
    EXPECT_NEAR(rig.bridge.rotor(i).omega_radps, w[i], 0.7) << i;
    EXPECT_TRUE(rig.bridge.rotor(i).online);
    EXPECT_EQ(rig.bridge.rotor(i).status_count, rig.status_sent[i]) << i;
    EXPECT_EQ(rig.escs[i]->error_count(), 0u) << i;
    // The kernel filter: an ESC hears the bridge only, never another ESC.
    EXPECT_EQ(rig.esc_ends[i]->counters().rx_frames, 100u * 4u) << i;  // 100 ticks x (3 command + 1 sync)
  }
  EXPECT_EQ(rig.bridge.rx_counters().dropped(), 0u);
  EXPECT_EQ(rig.bridge_order, rig.tap_order);  // every frame once, its own as their echo, in bus order
  EXPECT_EQ(rig.recorder.frames_recorded(), rig.bus.frames_carried());
  EXPECT_EQ(rig.recorder.stamps_raised(), 0u);
}

// The lockstep wait waits for status_count + status_lost: with frames lost, every Status an
// ESC sent must be either received or counted lost, never neither (a stall) nor both.
TEST(BridgeOnBus, UnderFrameLossEveryStatusIsReceivedOrCountedLost) {
  BusRig rig;
  rig.faults.set_rates({.loss = 0.1});
  const std::vector<double> w(6, 400.0);
  for (std::uint64_t t = 0; t < 1'000'000; t += kTickUs) rig.tick(w, t);
  std::uint64_t lost = 0;
  for (std::size_t i = 0; i < 6; ++i) {
    EXPECT_EQ(rig.bridge.rotor(i).status_count + rig.faults.status_lost(i), rig.status_sent[i]) << i;
    EXPECT_GT(rig.status_sent[i], 95u) << i;  // 100 Hz for 1 s
    lost += rig.faults.status_lost(i);
    EXPECT_NEAR(rig.bridge.rotor(i).omega_radps, 400.0, 1.0) << i;  // the last command held
    EXPECT_GT(rig.escs[i]->error_count(), 0u) << i;                 // commands lost in part: counted by the ESC
  }
  // A 3-frame Status survives 10 % loss with probability 0.9^3: about 27 % are destroyed.
  const double sent = static_cast<double>(rig.status_sent[0]) * 6;
  EXPECT_NEAR(static_cast<double>(lost), sent * (1 - 0.729), 5 * std::sqrt(sent * 0.271 * 0.729));
  EXPECT_GT(rig.faults.counters().lost_frames, 0u);
}

// Corruption reaches the codec as a wrong toggle: dropped and counted, and the lockstep
// accounting holds as for loss.
TEST(BridgeOnBus, UnderCorruptionEveryStatusIsReceivedOrCountedLost) {
  BusRig rig;
  rig.faults.set_rates({.corruption = 0.05});
  const std::vector<double> w(6, 450.0);
  for (std::uint64_t t = 0; t < 500'000; t += kTickUs) rig.tick(w, t);
  for (std::size_t i = 0; i < 6; ++i) {
    EXPECT_EQ(rig.bridge.rotor(i).status_count + rig.faults.status_lost(i), rig.status_sent[i]) << i;
  }
  EXPECT_GT(rig.bridge.rx_counters().errors(), 0u);
  EXPECT_GT(rig.faults.counters().corrupted_frames, 0u);
}
