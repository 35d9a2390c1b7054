// Node logic in one process, in milliseconds: the plant and the controller on an in-memory
// bus, stepped by the framework's harness on a simulated clock (node/testing.hpp). These
// are the lockstep protocol cases that were caught only in 1-4 minute sandbox runs before.
#include <gtest/gtest.h>

#include <iomanip>
#include <sstream>
#include <tuple>

#include "hil/controller/controller_node.hpp"
#include "hil/node/testing.hpp"
#include "hil/plant/plant_node.hpp"

using namespace hil;
using namespace std::chrono_literals;
using node::NodeName;

namespace {

config::RunConfig sil_config(double duration_s) {
  config::RunConfig rc;
  rc.airframe_path = std::string(HIL_SOURCE_DIR) + "/airframes/tilt-hex.yaml";
  rc.duration_s = duration_s;
  rc.ground_station = false;
  rc.p0_W_m = Eigen::Vector3d(0.1, 0.0, 0.0);  // 10 cm off the reference
  return rc;
}

// Everything a test's peer wrote or read on the bus, as a node of its own.
struct Peer {
  explicit Peer(node::MemoryBus& bus) : ports(bus) {}
  node::Ports ports;
};

// A controller on the bus, and the test as its plant: what the plant would write and read.
struct ControllerOnBus {
  const config::RunConfig rc = sil_config(1.0);
  node::MemoryBus bus;
  Peer plant{bus};
  node::Output<node::topic::StateMeasurement>& meas = plant.ports.output<node::topic::StateMeasurement>();
  node::Output<node::topic::EscTelemetry>& tel = plant.ports.output<node::topic::EscTelemetry>();
  node::Input<node::topic::RotorCommand>& commands = plant.ports.input<node::topic::RotorCommand>();
  node::Input<node::topic::RunEvent>& events = plant.ports.input<node::topic::RunEvent>();
  node::Ports ports{bus};
  std::ostringstream log;
  const config::LoadedRun run = config::load_run(rc);
  controller::ControllerNode ctl{run, ports, log};
  node::testing::Harness h{bus};
  ControllerOnBus() { h.add(ctl); }
};

// A plant on the bus, on the harness' clock; the test plays its peers (the controller is
// ready at once).
struct PlantOnBus {
  explicit PlantOnBus(config::RunConfig c) : rc(std::move(c)) {
    controller_state.set(msg::NODE_READY, 0);
    h.add(plant, &lifecycle);
  }
  const config::RunConfig rc;
  const config::LoadedRun run = config::load_run(rc);
  node::MemoryBus bus;
  node::Ports ports{bus}, peer_ports{bus};
  node::Lifecycle lifecycle{ports, NodeName::kPlant}, controller_state{peer_ports, NodeName::kController};
  std::ostringstream log;
  node::testing::Harness h{bus};
  plant::PlantNode plant{run, ports, lifecycle, log, [this] { return h.now(); }};
};

}  // namespace

// The plant re-sends a measurement it got no answer to (its reader may have been matching):
// the controller answers each tick once.
TEST(ControllerNode, AResentMeasurementIsAnsweredOnce) {
  ControllerOnBus b;
  auto [meas, tel, commands, events, ctl, h] = std::tie(b.meas, b.tel, b.commands, b.events, b.ctl, b.h);
  msg::EscTelemetry t;
  t.rotors().resize(6);
  tel.write(t);
  msg::StateMeasurement m;
  m.seq(0);
  meas.write(m);
  meas.write(m);  // the re-send
  h.run([] { return false; }, 20ms);
  const auto answers = commands.take_all();
  ASSERT_EQ(answers.size(), 1u);
  EXPECT_EQ(answers[0].seq(), 0u);
  EXPECT_EQ(answers[0].omega_cmd_radps().size(), 6u);
}

// Lockstep: the controller answers a measurement only with the telemetry of its time; a
// source that does not deliver it is waited for once (a quarter of the peer timeout), and
// the answer then goes out with a telemetry_silent event.
TEST(ControllerNode, WaitsForTheTicksTelemetryOnceThenGoesOn) {
  ControllerOnBus b;
  auto [meas, tel, commands, events, ctl, h] = std::tie(b.meas, b.tel, b.commands, b.events, b.ctl, b.h);
  const config::RunConfig& rc = b.rc;
  msg::EscTelemetry t;
  t.rotors().resize(6);
  t.sim_time_ns(0);
  tel.write(t);
  msg::StateMeasurement m;
  m.seq(1);
  m.sim_time_ns(2'000'000);
  meas.write(m);
  h.run([] { return false; }, 100ms);
  EXPECT_TRUE(commands.take_all().empty()) << "no answer before the telemetry of t = 2 ms";
  t.sim_time_ns(2'000'000);
  tel.write(t);
  h.run([] { return false; }, 1ms);
  EXPECT_EQ(commands.take_all().size(), 1u);
  m.seq(2);
  m.sim_time_ns(4'000'000);
  meas.write(m);
  const auto t0 = h.now();
  ASSERT_TRUE(h.run([&] { return commands.wait(0ns); }, 2s));
  EXPECT_NEAR(std::chrono::duration<double>(h.now() - t0).count(), rc.peer_timeout_s / 4, 0.01);
  bool silent = false;
  for (const auto& e : events.take_all()) silent |= std::string(e.kind()) == "telemetry_silent";
  EXPECT_TRUE(silent);
}

TEST(ControllerNode, ASilentPlantEndsTheRunWithStatusThree) {
  ControllerOnBus b;
  auto [meas, tel, commands, events, ctl, h] = std::tie(b.meas, b.tel, b.commands, b.events, b.ctl, b.h);
  const config::RunConfig& rc = b.rc;
  msg::StateMeasurement m;
  meas.write(m);
  const auto t0 = h.now();
  ASSERT_TRUE(h.run([&] { return ctl.failure().has_value(); }, 10s));
  EXPECT_EQ(ctl.exit_code(), 3);
  EXPECT_NEAR(std::chrono::duration<double>(h.now() - t0).count(), rc.peer_timeout_s, 0.06);
  const auto e = events.take_all();
  ASSERT_FALSE(e.empty());
  EXPECT_EQ(std::string(e.back().kind()), "peer_silent");
}

// The plant waits for every peer of the wiring table to be ready before its first tick.
TEST(PlantNode, StartsOnlyWhenEveryPeerIsReady) {
  const config::RunConfig rc = sil_config(1.0);
  node::MemoryBus bus;
  node::Ports ports(bus);
  node::Lifecycle lifecycle(ports, NodeName::kPlant);
  std::ostringstream log;
  const config::LoadedRun run = config::load_run(rc);
  plant::PlantNode plant(run, ports, lifecycle, log);
  std::string why;
  lifecycle.poll();
  EXPECT_FALSE(plant.ready(why));
  EXPECT_EQ(why, "controller not ready");
  node::Ports c(bus);
  node::Lifecycle ctl(c, NodeName::kController);
  ctl.set(msg::NODE_READY, 0);
  lifecycle.poll();
  EXPECT_TRUE(plant.ready(why));
}

// Lockstep: no command for the tick, the measurement goes out again every 100 ms, and after
// the peer timeout the run ends with exit status 3 and a peer_silent event.
TEST(PlantNode, ASilentControllerEndsTheRunWithStatusThree) {
  PlantOnBus p(sil_config(1.0));
  const config::RunConfig& rc = p.rc;
  node::testing::Harness& h = p.h;
  plant::PlantNode& plant = p.plant;
  Peer ctl(p.bus);
  auto& meas = ctl.ports.input<node::topic::StateMeasurement>();
  auto& events = ctl.ports.input<node::topic::RunEvent>();
  const auto t0 = h.now();
  ASSERT_TRUE(h.run([&] { return plant.failure().has_value(); }, 10s));
  EXPECT_EQ(plant.exit_code(), 3);
  EXPECT_NEAR(std::chrono::duration<double>(h.now() - t0).count(), rc.peer_timeout_s, 0.11);
  const auto sent = meas.take_all();
  EXPECT_EQ(sent.size(), 1u + static_cast<size_t>(rc.peer_timeout_s / 0.1)) << "the first and one re-send per 100 ms";
  for (const auto& m : sent) EXPECT_EQ(m.seq(), 0u);
  const auto e = events.take_all();
  ASSERT_FALSE(e.empty());
  EXPECT_EQ(std::string(e.back().kind()), "peer_silent");
  EXPECT_EQ(std::string(e.back().text()), "no rotor command from the controller for 2.000000 s");
  EXPECT_EQ(h.failures(), "plant: peer_silent at t = 0 s: no rotor command from the controller for 2.000000 s, stopping\n");
}

// Real time, a drill that kills the ground station at 0.2 s and restarts it 0.1 s later: the
// plant's late ticks are the drill's doing (counted apart) from the kill until the restarted
// node runs, however long its start-up takes, and the machine's again from then on.
TEST(PlantNode, RealTimeLateTicksAreTheDrillsUntilTheRestartedNodeRuns) {
  config::RunConfig rc = sil_config(1.0);
  rc.time_mode = config::TimeMode::kRealtime;
  config::Fault kill;
  kill.t_s = 0.2;
  kill.kind = config::FaultKind::kProcessKill;
  kill.node = "ground_station";
  kill.duration_s = 0.1;
  rc.faults = {kill};
  PlantOnBus p(rc);
  node::MemoryBus& bus = p.bus;
  node::testing::Harness& h = p.h;
  plant::PlantNode& plant = p.plant;
  node::Ports gs_ports(bus);
  node::Lifecycle gs(gs_ports, NodeName::kGroundStation);
  gs.set(msg::NODE_RUNNING, 0);
  // The test is the controller: it answers every measurement at once.
  Peer ctl(bus);
  auto& meas = ctl.ports.input<node::topic::StateMeasurement>();
  auto& cmd_out = ctl.ports.output<node::topic::RotorCommand>();
  msg::StateMeasurement m;
  msg::RotorCommand cmd;
  cmd.omega_cmd_radps(std::vector<double>(6, 400.0));
  auto run_to = [&](double t_s) {
    ASSERT_TRUE(h.run(
        [&] {
          p.lifecycle.poll();
          while (meas.take(m)) {
            cmd.seq(m.seq());
            cmd_out.write(cmd);
          }
          return plant.sim_time_ns() >= static_cast<std::uint64_t>(t_s * 1e9);
        },
        2s));
  };
  // The machine stalls the plant for 20 ms: the next 10 ticks are late.
  auto stall_then_run_to = [&](double t_s) {
    h.advance(20ms);
    run_to(t_s);
  };
  auto misses = [&] {
    nlohmann::json j;
    plant.stats(j);
    return std::pair{j["deadline_misses"].get<int>(), j["deadline_misses_in_drill_outages"].get<int>()};
  };
  run_to(0.1);
  stall_then_run_to(0.15);  // before the kill: the machine's
  run_to(0.25);
  stall_then_run_to(0.28);  // killed: the drill's
  run_to(0.4);
  stall_then_run_to(0.45);  // past the 0.1 s, the restart not running yet: still the drill's
  const auto [machine, drill] = misses();
  EXPECT_GE(machine, 9);
  EXPECT_LE(machine, 11);
  EXPECT_GE(drill, 18);
  EXPECT_LE(drill, 22);
  node::Ports restarted_ports(bus);
  node::Lifecycle restarted(restarted_ports, NodeName::kGroundStation);
  restarted.set(msg::NODE_READY, 0);
  restarted.set(msg::NODE_RUNNING, 0);
  run_to(0.5);
  stall_then_run_to(0.6);  // the restart runs: the machine's again
  const auto [machine_after, drill_after] = misses();
  EXPECT_EQ(drill_after, drill);
  EXPECT_GE(machine_after - machine, 9);
  EXPECT_LE(machine_after - machine, 11);
}

// The closed loop in one process: plant and controller on the bus, lockstep, 2 s. The vehicle
// flies to the reference (started 10 cm off; thesis Prop. 5.1: exponentially stable), and two
// runs give the same samples (lockstep is deterministic whatever the stepping order).
TEST(ClosedLoop, PlantAndControllerInProcessConvergeAndRepeat) {
  const config::RunConfig rc = sil_config(2.0);
  std::vector<msg::VehicleState> runs[2];
  for (auto& states : runs) {
    node::MemoryBus bus;
    Peer recorder(bus);
    auto& truth = recorder.ports.input<node::topic::VehicleState>();
    node::Ports pp(bus), cp(bus);
    node::Lifecycle lifecycle(pp, NodeName::kPlant);
    std::ostringstream log;
    node::Lifecycle controller_state(cp, NodeName::kController);
    node::testing::Harness h(bus);
    const config::LoadedRun run = config::load_run(rc);
    plant::PlantNode plant(run, pp, lifecycle, log, [&] { return h.now(); });
    controller::ControllerNode ctl(run, cp, log);
    h.add(plant, &lifecycle);
    h.add(ctl, &controller_state);
    ASSERT_TRUE(h.run([&] { return plant.done(); }, 60s)) << log.str();
    plant.end(h.now());
    EXPECT_EQ(plant.exit_code(), 0);
    states = truth.take_all();
  }
  ASSERT_EQ(runs[0].size(), 1001u);  // t = 0, 2 ms, ..., 2 s
  ASSERT_EQ(runs[1].size(), runs[0].size());
  const auto& last = runs[0].back();
  EXPECT_LT(std::hypot(last.p_W_m()[0], last.p_W_m()[1], last.p_W_m()[2]), 0.02);
  // Every sample, every field (time, seq, position, velocity, attitude, rate), bit for bit.
  int differing = 0;
  for (std::size_t k = 0; k < runs[0].size(); ++k) {
    if (runs[0][k] == runs[1][k]) continue;
    if (differing++ == 0) {
      ADD_FAILURE() << std::setprecision(17) << "first differing sample " << k << " (t = " << runs[0][k].sim_time_ns() << " / "
                    << runs[1][k].sim_time_ns() << " ns, x = " << runs[0][k].p_W_m()[0] << " / " << runs[1][k].p_W_m()[0]
                    << " m)";
    }
  }
  EXPECT_EQ(differing, 0) << "samples of the two runs that differ";
}
