// The CAN bridge node and six virtual ESC nodes in one process: the framework's in-memory
// ports, the in-memory CAN bus, the framework's simulated clock. A stand-in for the plant
// and the controller sends one rotor command per lockstep tick once the telemetry of the
// previous one is in. The lockstep cases that were caught in the sandbox only, each in
// milliseconds: the first Status on the period grid, a late ESC that reports again, a
// restarted ESC joining the running clock at its first GlobalTimeSync, a silent command
// source ending the bridge with exit status 3.
#include <gtest/gtest.h>

#include <memory>
#include <sstream>
#include <vector>

#include "hil/can/bridge_node.hpp"
#include "hil/can/memory_can_bus.hpp"
#include "hil/node/testing.hpp"
#include "hil/virtual_esc/esc_node.hpp"

using namespace hil;
using namespace hil::can;
using namespace std::chrono_literals;
using node::Clock;

namespace {

constexpr std::uint64_t kTickNs = 2'000'000;  // 500 Hz

config::RunConfig run_config(config::TimeMode mode = config::TimeMode::kLockstep, std::vector<config::Fault> faults = {}) {
  config::RunConfig rc;
  rc.faults = std::move(faults);
  rc.airframe_path = std::string(HIL_SOURCE_DIR) + "/airframes/tilt-hex.yaml";
  rc.wiring = config::Wiring::kHil;
  rc.time_mode = mode;
  return rc;
}

// The plant and the controller as the bridge sees them in lockstep: command k at k * 2 ms
// once the telemetry of command k - 1 is in; every telemetry sample kept.
class Driver final : public node::Node {
 public:
  explicit Driver(node::Ports& p)
      : cmd_(p.output<node::topic::RotorCommand>()),
        tel_(p.input<node::topic::EscTelemetry>()),
        events_(p.input<node::topic::RunEvent>()) {}
  std::string name() const override { return "driver"; }
  node::Wake step(Clock::time_point) override {
    msg::EscTelemetry t;
    while (tel_.take(t)) {
      telemetry.push_back(t);
      if (t.seq() + 1 == seq_) waiting_ = false;
    }
    msg::RunEvent e;
    while (events_.take(e)) event_kinds.push_back(std::string(e.kind()));
    if (go && !waiting_ && seq_ < ticks) {
      msg::RotorCommand c;
      c.seq(seq_);
      c.sim_time_ns(seq_ * kTickNs);
      c.omega_cmd_radps(std::vector<double>(6, 400.0));
      cmd_.write(c);
      ++seq_;
      waiting_ = true;
    }
    return {&tel_, 50ms};
  }
  bool done() const override { return false; }
  std::uint32_t sent() const { return seq_; }
  // n commands at once, as a controller's while the bridge was not scheduled.
  void burst(std::uint32_t n, double omega_radps) {
    for (std::uint32_t k = 0; k < n; ++k, ++seq_) {
      msg::RotorCommand c;
      c.seq(seq_);
      c.sim_time_ns(seq_ * kTickNs);
      c.omega_cmd_radps(std::vector<double>(6, omega_radps + k));
      cmd_.write(c);
    }
  }

  bool go = false;
  std::uint32_t ticks = 0;  // commands to send (a silent source stops there)
  std::vector<msg::EscTelemetry> telemetry;
  std::vector<std::string> event_kinds;

 private:
  node::Output<node::topic::RotorCommand>& cmd_;
  node::Input<node::topic::EscTelemetry>& tel_;
  node::Input<node::topic::RunEvent>& events_;
  std::uint32_t seq_ = 0;
  bool waiting_ = false;
};

// One ESC's place on the bus: it can freeze (not stepped: frames wait in its queue), be
// killed (its endpoint leaves the bus) and be restarted (a new ESC, --restarted).
class EscSlot final : public node::Node {
 public:
  EscSlot(const config::LoadedRun& run, int rotor, MemoryCanBus& bus, std::ostream& log)
      : run_(run), rotor_(rotor), bus_(bus), log_(log) {
    start(false);
  }
  void start(bool restarted) {
    MemoryCanEndpointOptions o;
    o.filters = esc_filters(static_cast<std::uint8_t>(run_.config.esc_node_id_base + rotor_));  // as hil-virtual-esc
    end_ = std::make_unique<MemoryCanEndpoint>(bus_, o);
    esc_ = std::make_unique<EscNode>(run_, rotor_, restarted, *end_, nullptr, log_);
  }
  void kill() {
    esc_.reset();
    end_.reset();
  }
  std::string name() const override { return "slot"; }
  node::Wake step(Clock::time_point now) override {
    if (!esc_ || frozen) return {nullptr, 1h};
    return esc_->step(now);
  }
  bool done() const override { return false; }
  const EscNode* esc() const { return esc_.get(); }
  bool frozen = false;

 private:
  const config::LoadedRun& run_;
  int rotor_;
  MemoryCanBus& bus_;
  std::ostream& log_;
  std::unique_ptr<MemoryCanEndpoint> end_;
  std::unique_ptr<EscNode> esc_;
};

struct Rig {
  config::RunConfig rc;
  const config::LoadedRun run = config::load_run(rc);
  std::ostringstream log;
  node::MemoryBus ports;
  node::testing::Harness h{ports};
  MemoryCanBus can{[this] {
    return static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::microseconds>(h.now().time_since_epoch()).count());
  }};
  MemoryCanEndpoint bridge_end{can, own_echo()};
  node::Ports bridge_ports{ports}, driver_ports{ports};
  BridgeNode bridge{run, bridge_ports, bridge_end, log};
  Driver driver{driver_ports};
  std::vector<std::unique_ptr<EscSlot>> escs;

  static MemoryCanEndpointOptions own_echo() {
    MemoryCanEndpointOptions o;
    o.receive_own_messages = true;
    return o;
  }
  explicit Rig(config::TimeMode mode = config::TimeMode::kLockstep, std::vector<config::Fault> faults = {})
      : rc(run_config(mode, std::move(faults))) {
    for (int i = 0; i < 6; ++i) escs.push_back(std::make_unique<EscSlot>(run, i, can, log));
    h.add(bridge);
    for (auto& e : escs) h.add(*e);
    h.add(driver);
    EXPECT_TRUE(h.run([&] { return bridge.discovered(); }, 5s)) << log.str();
    driver.go = true;
  }
  // Runs until the driver has the telemetry of `ticks` commands.
  bool run_ticks(std::uint32_t ticks, Clock::duration limit = 10s) {
    driver.ticks = ticks;
    return h.run([&] { return driver.telemetry.size() >= ticks; }, limit);
  }
  std::uint32_t age_us(std::size_t tick, int rotor) const {
    return driver.telemetry[tick].rotors()[static_cast<size_t>(rotor)].status_age_us();
  }
};

}  // namespace

// The ESC reports at its first tick, then on the 10 ms grid, exactly where the bridge waits
// for it (when the two grids disagreed, every HIL run stalled at each ESC): no tick waits,
// and each tick's telemetry has the age of the last grid point.
TEST(BridgeNode, TheFirstStatusIsOnThePeriodGridTheBridgeWaitsOn) {
  Rig rig;
  const auto t0 = rig.h.now();
  ASSERT_TRUE(rig.run_ticks(100)) << rig.log.str();
  EXPECT_EQ(rig.bridge.late_status(), 0u) << rig.log.str();
  EXPECT_LT(rig.h.now() - t0, 50ms) << "no tick waited for a Status (a wait is 20 ms a round)";
  for (std::size_t k = 0; k < 100; ++k) {
    const std::uint64_t end_us = (k + 1) * 2000;  // the tick's end: when its Status are due
    // The first Status at the first tick (2 ms), then at 10, 20, ... ms.
    const std::uint64_t last_us = end_us < 10'000 ? 2000 : end_us / 10'000 * 10'000;
    const auto want = static_cast<std::uint32_t>(end_us - last_us);
    for (int i = 0; i < 6; ++i) ASSERT_EQ(rig.age_us(k, i), want) << "tick " << k << " rotor " << i + 1;
  }
  for (int i = 0; i < 6; ++i) {
    EXPECT_TRUE(rig.driver.telemetry.back().rotors()[static_cast<size_t>(i)].online());
    EXPECT_NEAR(rig.driver.telemetry.back().rotors()[static_cast<size_t>(i)].omega_radps(), 400.0, 1.0);
    EXPECT_EQ(rig.escs[static_cast<size_t>(i)]->esc()->esc().time_us(), 200'000u);
  }
}

// A drill's esc_restart: the bridge sends RestartNode to the ESC of rotor 2 in the tick of
// its time; the ESC answers ok and restarts there (motor stopped, initialising for 500 ms,
// Status on its grid throughout, so no tick waits), the other ESCs run on.
TEST(BridgeNode, AnEscRestartFaultRestartsTheEscOverDroneCan) {
  config::Fault f;
  f.kind = config::FaultKind::kEscRestart;
  f.t_s = 0.1;
  f.rotors = {1};
  Rig rig(config::TimeMode::kLockstep, {f});
  ASSERT_TRUE(rig.run_ticks(100)) << rig.log.str();
  const VirtualEsc& esc = rig.escs[1]->esc()->esc();
  EXPECT_EQ(esc.restarts(), 1u);
  EXPECT_TRUE(esc.initializing());
  EXPECT_EQ(rig.escs[0]->esc()->esc().restarts(), 0u);
  EXPECT_EQ(rig.bridge.late_status(), 0u) << rig.log.str();
  nlohmann::json j;
  rig.bridge.stats(j);
  EXPECT_EQ(j["esc_restarts_confirmed"], nlohmann::json::array({0, 1, 0, 0, 0, 0}));
  EXPECT_LT(rig.driver.telemetry.back().rotors()[1].omega_radps(), 200.0) << "rotor 2 spinning down";
  EXPECT_NEAR(rig.driver.telemetry.back().rotors()[0].omega_radps(), 400.0, 1.0);
  EXPECT_NE(std::find(rig.driver.event_kinds.begin(), rig.driver.event_kinds.end(), "fault"), rig.driver.event_kinds.end());
  EXPECT_NE(rig.log.str().find("restarted the ESC (RestartNode)"), std::string::npos) << rig.log.str();
}

// A frozen ESC misses a Status: the tick waits half the peer timeout, counts it late and
// goes on without it. Thawed, the ESC works off its queue, reports again, and is waited for
// again from the next grid point: one late Status in all.
TEST(BridgeNode, ALateEscThatReportsAgainIsWaitedForAgain) {
  Rig rig;
  ASSERT_TRUE(rig.run_ticks(20));
  rig.escs[2]->frozen = true;
  const auto frozen_at = rig.h.now();
  ASSERT_TRUE(rig.run_ticks(40)) << rig.log.str();
  EXPECT_EQ(rig.bridge.late_status(), 1u);
  EXPECT_TRUE(rig.bridge.late(2));
  EXPECT_GE(rig.h.now() - frozen_at, 1s) << "the wait: half the 2 s peer timeout";
  EXPECT_NE(rig.log.str().find("ESC of rotor 3 missed its Status at t = 0.05 s"), std::string::npos) << rig.log.str();
  const std::uint64_t before = rig.bridge.bridge().rotor(2).status_count;
  rig.escs[2]->frozen = false;
  const auto thawed_at = rig.h.now();
  ASSERT_TRUE(rig.run_ticks(100)) << rig.log.str();
  EXPECT_FALSE(rig.bridge.late(2));
  EXPECT_EQ(rig.bridge.late_status(), 1u) << "waited for again, and answered";
  EXPECT_LT(rig.h.now() - thawed_at, 100ms);
  EXPECT_GT(rig.bridge.bridge().rotor(2).status_count, before + 10);
  EXPECT_EQ(rig.age_us(99, 2), 0u);  // 200 ms: on the grid, fresh
  EXPECT_TRUE(rig.driver.telemetry.back().rotors()[2].online());
}

// A killed ESC is missed once (late), then offline; restarted (--restarted) it takes its
// clock from the first GlobalTimeSync it hears, not from 0, reports, and is waited for on
// the grid again.
TEST(BridgeNode, ARestartedEscJoinsTheRunningClockAtItsFirstTimeSync) {
  Rig rig;
  ASSERT_TRUE(rig.run_ticks(50));
  rig.escs[4]->kill();
  ASSERT_TRUE(rig.run_ticks(250)) << rig.log.str();  // 500 ms: offline after 300 ms silent
  EXPECT_EQ(rig.bridge.late_status(), 1u);
  EXPECT_FALSE(rig.driver.telemetry.back().rotors()[4].online());
  rig.escs[4]->start(true);
  rig.driver.ticks = 300;
  ASSERT_TRUE(rig.h.run([&] { return rig.escs[4]->esc()->esc().time_us() != 0; }, 1s));
  // Its first sync carried the end of tick 250 (502 ms): that is its clock, at rest.
  EXPECT_EQ(rig.escs[4]->esc()->esc().time_us(), 502'000u);
  EXPECT_LT(rig.escs[4]->esc()->esc().motor().state().speed_radps, 1.0);
  ASSERT_TRUE(rig.run_ticks(300)) << rig.log.str();
  EXPECT_EQ(rig.escs[4]->esc()->esc().time_us(), 600'000u);
  EXPECT_EQ(rig.escs[0]->esc()->esc().time_us(), 600'000u);
  EXPECT_TRUE(rig.driver.telemetry.back().rotors()[4].online());
  EXPECT_FALSE(rig.bridge.late(4));
  EXPECT_EQ(rig.bridge.late_status(), 1u) << "the restarted ESC is on the grid the bridge waits on";
  EXPECT_EQ(rig.age_us(299, 4), 0u);
}

// The command source falls silent (the controller died): after the 2 s peer timeout the
// bridge says so (peer_silent) and ends with exit status 3.
TEST(BridgeNode, ASilentCommandSourceEndsTheBridgeWithExitStatus3) {
  Rig rig;
  ASSERT_TRUE(rig.run_ticks(30));
  const auto silent_at = rig.h.now();
  ASSERT_TRUE(rig.h.run([&] { return rig.bridge.failure().has_value(); }, 5s));
  EXPECT_EQ(rig.bridge.exit_code(), 3);
  EXPECT_NEAR(std::chrono::duration<double>(rig.h.now() - silent_at).count(), 2.0, 0.06);
  rig.h.run([] { return false; }, 1ms);  // the driver takes the event
  EXPECT_NE(std::find(rig.driver.event_kinds.begin(), rig.driver.event_kinds.end(), "peer_silent"), rig.driver.event_kinds.end());
  EXPECT_EQ(rig.bridge.sim_time_ns(), 30 * kTickNs);
  nlohmann::json j;
  rig.bridge.end(rig.h.now());
  rig.bridge.stats(j);
  EXPECT_EQ(j["late_status"], 0);
  EXPECT_EQ(j["rx_errors"], 0);
  EXPECT_EQ(j["frames_not_recorded"], 0);
}

// Real time: commands that queued while the bridge was not scheduled (the sandbox's one
// CPU) are stale. The bridge sends the newest, counts the others, and its NodeStatus and
// GlobalTimeSync keep their pace (taking the queue one by one, a bridge slower than its
// controller never left the loop, and the bus carried no time sync for seconds).
TEST(BridgeNode, RealTimeSendsTheNewestOfQueuedCommandsAndKeepsItsHousekeeping) {
  Rig rig(config::TimeMode::kRealtime);
  std::vector<Frame> bus;
  MemoryCanEndpointOptions all;
  all.receive_own_messages = true;
  MemoryCanEndpoint tap(rig.can, all);
  rig.driver.go = false;  // the test writes the commands
  for (int burst = 0; burst < 20; ++burst) {
    rig.driver.burst(10, 300.0 + 20 * burst);
    rig.h.run([] { return false; }, 100ms);
  }
  rig.h.run([] { return false; }, 600ms);  // 2.6 s from discovery: at least two 1 Hz NodeStatus, wherever it ended
  Frame f;
  int commands = 0, syncs = 0, node_status = 0;
  while (tap.receive(f, 0)) {
    const CanIdFields id = parse_can_id(f.id);
    if (id.source_node_id != 10 || id.kind != TransferKind::kMessage) continue;
    const std::uint8_t tail = f.data[f.len - 1];
    if (!tail_start_of_transfer(tail)) continue;  // one per transfer
    commands += id.data_type_id == RPMCommand::kDataTypeId;
    syncs += id.data_type_id == GlobalTimeSync::kDataTypeId;
    node_status += id.data_type_id == NodeStatus::kDataTypeId;
  }
  nlohmann::json j;
  rig.bridge.stats(j);
  EXPECT_EQ(commands, 20) << "one per burst, the newest";
  EXPECT_EQ(j["superseded_commands"], 20 * 9);
  EXPECT_GE(syncs, 4) << "2.6 s of real time: one every 0.5 s";
  EXPECT_GE(node_status, 2) << "1 Hz";
  // Each burst's telemetry answers its newest command (the driver takes it on its next step).
  rig.h.run([] { return false; }, 1ms);
  ASSERT_EQ(rig.driver.telemetry.size(), 20u);
  for (std::uint32_t b = 0; b < 20; ++b) EXPECT_EQ(rig.driver.telemetry[b].seq(), 10 * b + 9) << b;
}

namespace {
// The framework's wait for DDS to match, as the bridge sees it: every 20 ms, listen or not.
class MatchWait final : public node::Node {
 public:
  MatchWait(BridgeNode& bridge, bool listening) : bridge_(bridge), listening_(listening) {}
  std::string name() const override { return "match wait"; }
  node::Wake step(Clock::time_point now) override {
    if (listening_) bridge_.listen(now);
    return {nullptr, 20ms};
  }
  bool done() const override { return false; }

 private:
  BridgeNode& bridge_;
  bool listening_;
};
}  // namespace

// Real time: the ESCs report from their start, while the bridge's DDS ports may take a second
// to match (0.5-1.3 s in the sandbox). Listening, the bridge keeps every frame of that second
// and sends none (its discovery waits for the match); not listening, a socket's queue (a few
// hundred frames) overflowed, and every real-time HIL run in the sandbox logged some 2000
// CAN frames as not recorded.
TEST(BridgeNode, ListeningWhileDdsMatchesKeepsTheEscsFramesAndSendsNone) {
  for (bool listening : {false, true}) {
    SCOPED_TRACE(listening ? "listening" : "not listening");
    const config::RunConfig rc = run_config(config::TimeMode::kRealtime);
    const config::LoadedRun run = config::load_run(rc);
    std::ostringstream log;
    node::MemoryBus ports;
    node::testing::Harness h{ports};
    MemoryCanBus can{[&h] {
      return static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::microseconds>(h.now().time_since_epoch()).count());
    }};
    MemoryCanEndpointOptions socket;
    socket.receive_own_messages = true;
    socket.queue_frames = 300;  // the kernel's default receive queue holds about 300 frames
    MemoryCanEndpoint bridge_end(can, socket);
    MemoryCanEndpointOptions all;
    all.receive_own_messages = true;
    MemoryCanEndpoint tap(can, all);
    node::Ports bridge_ports(ports);
    BridgeNode bridge(run, bridge_ports, bridge_end, log);
    bridge.configure(h.now());
    MatchWait wait(bridge, listening);
    h.add(wait);
    std::vector<std::unique_ptr<EscSlot>> escs;
    for (int i = 0; i < 6; ++i) escs.push_back(std::make_unique<EscSlot>(run, i, can, log));
    for (auto& e : escs) h.add(*e);
    h.run([] { return false; }, 1s);
    if (listening) bridge.listen(h.now());
    nlohmann::json j;
    bridge.stats(j);
    Frame f;
    int from_escs = 0, from_bridge = 0;
    while (tap.receive(f, 0)) ++(parse_can_id(f.id).source_node_id == 10 ? from_bridge : from_escs);
    EXPECT_GT(from_escs, 1000) << log.str();
    EXPECT_EQ(from_bridge, 0);
    if (listening) {
      EXPECT_EQ(j["socket_rx_dropped"], 0);
      EXPECT_EQ(j["frames_recorded"], from_escs) << "every frame the bus carried, in the recorder";
    } else {
      EXPECT_GT(j["socket_rx_dropped"].get<int>(), 0) << "the case listening is for";
    }
  }
}
