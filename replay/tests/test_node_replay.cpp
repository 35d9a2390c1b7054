// Node replay in-process (node_replay.hpp): a run recorded here by flying the plant and the
// controller closed loop on a MemoryBus, then one node replayed against that log. The
// expected figures are computed here from the two command streams, independently of the
// replay's comparison.
#include <gtest/gtest.h>

#include <unistd.h>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "hil/controller/controller_node.hpp"
#include "hil/logs/cdr_payload.hpp"
#include "hil/logs/run_log_writer.hpp"
#include "hil/node/testing.hpp"
#include "hil/replay/node_replay.hpp"
#include "hil/replay/replay.hpp"
#include "node_replay_command.hpp"
#include "hil/plant/plant_node.hpp"

using namespace hil;
using namespace std::chrono_literals;
namespace fs = std::filesystem;

namespace {

// $TMPDIR/hil-node-replay-<pid>, removed when the test process ends.
struct ScratchDir {
  fs::path path = fs::temp_directory_path() / ("hil-node-replay-" + std::to_string(getpid()));
  ScratchDir() { fs::create_directories(path); }
  ~ScratchDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};
fs::path scratch(const std::string& name) {
  static const ScratchDir dir;
  return dir.path / name;
}

config::RunConfig sil_config(double duration_s) {
  config::RunConfig rc;
  rc.airframe_path = std::string(HIL_SOURCE_DIR) + "/airframes/tilt-hex.yaml";
  rc.duration_s = duration_s;
  rc.ground_station = false;
  rc.p0_W_m = Eigen::Vector3d(0.1, 0.0, 0.0);  // 10 cm off the reference
  return rc;
}

// What the recorder heard of a closed-loop run, per topic.
struct Recording {
  std::vector<msg::VehicleState> truth;
  std::vector<msg::StateMeasurement> meas;
  std::vector<msg::RotorCommand> commands;
  std::vector<msg::EscTelemetry> tel;
  std::vector<msg::ControllerStatus> status;
  std::vector<msg::RunEvent> events;
};

Recording fly(const config::RunConfig& rc) {
  node::MemoryBus bus;
  node::Ports rec(bus);
  auto& truth = rec.input<node::topic::VehicleState>();
  auto& meas = rec.input<node::topic::StateMeasurement>();
  auto& commands = rec.input<node::topic::RotorCommand>();
  auto& tel = rec.input<node::topic::EscTelemetry>();
  auto& status = rec.input<node::topic::ControllerStatus>();
  auto& events = rec.input<node::topic::RunEvent>();
  node::Ports pp(bus), cp(bus);
  node::Lifecycle lifecycle(pp, node::NodeName::kPlant), controller_state(cp, node::NodeName::kController);
  std::ostringstream log;
  node::testing::Harness h(bus);
  const config::LoadedRun run = config::load_run(rc);
  plant::PlantNode plant(run, pp, lifecycle, log, [&] { return h.now(); });
  controller::ControllerNode ctl(run, cp, log);
  h.add(plant, &lifecycle);
  h.add(ctl, &controller_state);
  EXPECT_TRUE(h.run([&] { return plant.done(); }, 600s)) << log.str();
  plant.end(h.now());
  return {truth.take_all(), meas.take_all(), commands.take_all(), tel.take_all(), status.take_all(), events.take_all()};
}

template <class Topic>
void write_topic(logs::RunLogWriter& w, const std::vector<typename Topic::Msg>& samples, std::int64_t& recv_ns) {
  typename Topic::PubSub type;
  const std::uint16_t id = w.add_topic(Topic::name, type.getName(), "");
  for (auto m : samples)
    w.write(id, recv_ns++, static_cast<std::int64_t>(m.sim_time_ns()), m.seq(), logs::serialize_sample(type, m));
}

// A node state recorded when the recorder had just received measurement `after_measurement`.
struct StateAt {
  msg::NodeState state;
  std::size_t after_measurement;
};

// The log a ground station would have written (topic by topic: the replay must not depend on
// the interleaving of the topics in the file).
void write_log(const Recording& r, const fs::path& path, const std::vector<StateAt>& states = {}) {
  fs::remove(path);
  logs::RunLogWriter w;
  w.open(path.string(), "test");
  std::int64_t recv_ns = 1;
  write_topic<node::topic::VehicleState>(w, r.truth, recv_ns);
  write_topic<node::topic::EscTelemetry>(w, r.tel, recv_ns);
  write_topic<node::topic::RotorCommand>(w, r.commands, recv_ns);
  const std::int64_t meas_recv_ns = recv_ns;  // measurement k was received at meas_recv_ns + k
  write_topic<node::topic::StateMeasurement>(w, r.meas, recv_ns);
  write_topic<node::topic::ControllerStatus>(w, r.status, recv_ns);
  write_topic<node::topic::RunEvent>(w, r.events, recv_ns);
  msg::NodeStatePubSubType type;
  const std::uint16_t id = w.add_topic(node::topic::NodeState::name, type.getName(), "");
  for (auto s : states) {
    w.write(id, meas_recv_ns + static_cast<std::int64_t>(s.after_measurement), static_cast<std::int64_t>(s.state.sim_time_ns()),
            s.state.seq(), logs::serialize_sample(type, s.state));
  }
  ASSERT_TRUE(w.close());
}

// One recorded 2 s run for the whole suite (a closed loop costs about a second).
struct Recorded {
  config::RunConfig rc = sil_config(2.0);
  Recording r = fly(rc);
  fs::path log = scratch("closed-loop.hlog");
  Recorded() { write_log(r, log); }
};
const Recorded& recorded() {
  static const Recorded rec;
  return rec;
}

// The airframe of `rc` with one more line in a `controller:` section.
std::string airframe_with_controller(const config::RunConfig& rc, const std::string& line, const std::string& name) {
  std::ifstream in(rc.airframe_path);
  std::stringstream text;
  text << in.rdbuf() << "controller:\n  " << line << "\n";
  const fs::path p = scratch(name);
  std::ofstream(p) << text.str();
  return p.string();
}

// A controller under `rc` fed tick by tick, independently of the replay: the telemetry of the
// tick, then its measurement, one step each.
std::vector<msg::RotorCommand> commands_of(const config::RunConfig& rc, const Recording& r) {
  node::MemoryBus bus;
  node::Ports feeder(bus);
  auto& meas = feeder.output<node::topic::StateMeasurement>();
  auto& tel = feeder.output<node::topic::EscTelemetry>();
  auto& commands = feeder.input<node::topic::RotorCommand>();
  node::Ports ports(bus);
  std::ostringstream log;
  const config::LoadedRun run = config::load_run(rc);
  controller::ControllerNode ctl(run, ports, log);
  auto now = node::Clock::time_point{} + 1h;
  for (std::size_t k = 0; k < r.meas.size(); ++k) {
    tel.write(r.tel[k]);
    meas.write(r.meas[k]);
    now += 2ms;
    ctl.step(now);
  }
  return commands.take_all();
}

TEST(NodeReplay, TheControllerOfARecordedRunReplaysBitForBit) {
  const Recorded& rec = recorded();
  ASSERT_EQ(rec.r.commands.size(), 1000u);  // t = 0, 2 ms, ..., 1.998 s
  std::ostringstream log;
  replay::NodeReplayResult res;
  std::string error;
  ASSERT_TRUE(replay::replay_node_log("controller", rec.rc, rec.log.string(), log, res, error)) << error;
  EXPECT_FALSE(res.diverged());
  ASSERT_EQ(res.streams.size(), 3u);
  const replay::StreamDiff& cmd = res.streams[0];
  EXPECT_EQ(cmd.topic, "hil/rotor_command");
  EXPECT_EQ(cmd.compared, rec.r.commands.size());
  EXPECT_EQ(cmd.identical, rec.r.commands.size());
  EXPECT_EQ(res.streams[1].identical, rec.r.status.size());
  EXPECT_FALSE(cmd.has_first);
  EXPECT_EQ(res.inputs_fed, rec.r.meas.size() + rec.r.tel.size() - 1) << "the final telemetry (t = 2 s) answers nothing";
  std::ostringstream text;
  replay::print_node_replay(res, text);
  EXPECT_NE(text.str().find("identical: 1000 rotor commands"), std::string::npos) << text.str();
}

// A changed position gain changes nothing while the controller holds the hover input (no valid
// measurement yet: the sensor's 12 ms delay) and every command from the first valid one on.
TEST(NodeReplay, AChangedGainDivergesFromTheFirstValidMeasurement) {
  const Recorded& rec = recorded();
  config::RunConfig rc = rec.rc;
  rc.airframe_path = airframe_with_controller(rc, "k_p: 6.0", "k_p.yaml");
  std::ostringstream log;
  replay::NodeReplayResult res;
  std::string error;
  ASSERT_TRUE(replay::replay_node_log("controller", rc, rec.log.string(), log, res, error)) << error;
  ASSERT_TRUE(res.diverged());
  const replay::StreamDiff& d = res.streams[0];

  // Expected: the recorded commands against a controller with the new gain, fed here.
  const std::vector<msg::RotorCommand> changed = commands_of(rc, rec.r);
  ASSERT_EQ(changed.size(), rec.r.commands.size());
  const auto first_valid = std::find_if(rec.r.meas.begin(), rec.r.meas.end(), [](const auto& m) { return m.valid(); });
  ASSERT_NE(first_valid, rec.r.meas.end());
  std::vector<double> max_abs(6, 0.0);
  std::map<int, double> max_per_second;
  std::size_t differ = 0;
  long first = -1;
  int first_rotor = -1;
  for (std::size_t k = 0; k < changed.size(); ++k) {
    const auto& a = rec.r.commands[k].omega_cmd_radps();
    const auto& b = changed[k].omega_cmd_radps();
    bool any = false;
    for (int i = 0; i < 6; ++i) {
      const double dw = std::abs(a[static_cast<size_t>(i)] - b[static_cast<size_t>(i)]);
      max_abs[static_cast<size_t>(i)] = std::max(max_abs[static_cast<size_t>(i)], dw);
      const int second = static_cast<int>(rec.r.commands[k].sim_time_ns() / 1'000'000'000);
      max_per_second[second] = std::max(max_per_second[second], dw);
      if (a[static_cast<size_t>(i)] != b[static_cast<size_t>(i)] && !any) {
        any = true;
        if (first < 0) {
          first = static_cast<long>(k);
          first_rotor = i;
        }
      }
    }
    differ += any;
  }
  ASSERT_GE(first, 0);
  EXPECT_EQ(rec.r.commands[static_cast<size_t>(first)].seq(), first_valid->seq()) << "the first tick the gain acts on";
  ASSERT_TRUE(d.has_first);
  EXPECT_EQ(d.first_seq, first_valid->seq());
  EXPECT_EQ(d.first_t_ns, static_cast<std::int64_t>(first_valid->sim_time_ns()));
  EXPECT_EQ(d.first_channel, first_rotor);
  EXPECT_EQ(d.first_recorded, rec.r.commands[static_cast<size_t>(first)].omega_cmd_radps()[static_cast<size_t>(first_rotor)]);
  EXPECT_EQ(d.first_replayed, changed[static_cast<size_t>(first)].omega_cmd_radps()[static_cast<size_t>(first_rotor)]);
  EXPECT_EQ(d.compared - d.identical, differ);
  ASSERT_EQ(d.max_abs.size(), 6u);
  for (int i = 0; i < 6; ++i) EXPECT_EQ(d.max_abs[static_cast<size_t>(i)], max_abs[static_cast<size_t>(i)]) << "rotor " << i + 1;
  EXPECT_GT(*std::max_element(d.max_abs.begin(), d.max_abs.end()), 0.0);
  ASSERT_EQ(d.bin_max.size(), max_per_second.size());
  for (const auto& [second, v] : max_per_second)
    EXPECT_EQ(*std::max_element(d.bin_max[static_cast<size_t>(second)].begin(), d.bin_max[static_cast<size_t>(second)].end()), v);
}

// The plant fed the recorded commands reproduces the recorded states; more sensor noise
// changes the measurements only (open loop: the commands stay the recorded ones).
TEST(NodeReplay, ThePlantReplaysBitForBitAndSensorNoiseChangesOnlyTheMeasurement) {
  const Recorded& rec = recorded();
  std::ostringstream log;
  replay::NodeReplayResult res;
  std::string error;
  ASSERT_TRUE(replay::replay_node_log("plant", rec.rc, rec.log.string(), log, res, error)) << error;
  EXPECT_FALSE(res.diverged());
  ASSERT_EQ(res.streams.size(), 4u);
  EXPECT_EQ(res.streams[0].topic, "hil/vehicle_state");
  EXPECT_EQ(res.streams[0].identical, rec.r.truth.size());
  EXPECT_EQ(res.streams[1].identical, rec.r.meas.size());
  EXPECT_EQ(res.streams[2].identical, rec.r.tel.size());

  config::RunConfig noisy = rec.rc;
  noisy.sensor_noise_scale = 2.0;
  ASSERT_TRUE(replay::replay_node_log("plant", noisy, rec.log.string(), log, res, error)) << error;
  EXPECT_FALSE(res.streams[0].diverged()) << "the vehicle state does not depend on the sensor";
  const replay::StreamDiff& m = res.streams[1];
  ASSERT_TRUE(m.diverged());
  const auto first_valid = std::find_if(rec.r.meas.begin(), rec.r.meas.end(), [](const auto& x) { return x.valid(); });
  EXPECT_EQ(m.first_seq, first_valid->seq());
  EXPECT_GT(m.max_abs[0], 0.0);  // p_W_m
}

TEST(NodeReplay, TheHilPlantIsRefusedWithTheReason) {
  const Recorded& rec = recorded();
  config::RunConfig rc = rec.rc;
  rc.wiring = config::Wiring::kHil;
  std::ostringstream log;
  replay::NodeReplayResult res;
  std::string error;
  EXPECT_FALSE(replay::replay_node_log("plant", rc, rec.log.string(), log, res, error));
  EXPECT_NE(error.find("motor wiring"), std::string::npos) << error;
}

// Measurements the log lost (a recorder restart) are not the controller's divergence: the
// comparison ends before the gap and says why.
TEST(NodeReplay, AGapInTheRecordedInputsEndsTheComparisonThere) {
  const Recorded& rec = recorded();
  Recording gap = rec.r;
  gap.meas.erase(gap.meas.begin() + 500, gap.meas.begin() + 510);
  const fs::path path = scratch("gap.hlog");
  write_log(gap, path);
  std::ostringstream log;
  replay::NodeReplayResult res;
  std::string error;
  ASSERT_TRUE(replay::replay_node_log("controller", rec.rc, path.string(), log, res, error)) << error;
  EXPECT_FALSE(res.diverged());
  EXPECT_NEAR(res.compared_until_s, 1e-9 * static_cast<double>(rec.r.meas[499].sim_time_ns()), 1e-6);
  EXPECT_EQ(res.streams[0].compared, 500u);
  ASSERT_FALSE(res.notes.empty());
  EXPECT_NE(res.notes[0].find("misses state measurements 500 to 509"), std::string::npos) << res.notes[0];
}

// A recorder that started late: the controller's state at the first recorded tick is unknown.
TEST(NodeReplay, ALogStartingAfterTickZeroComparesNothingAndSaysWhy) {
  const Recorded& rec = recorded();
  Recording late = rec.r;
  late.meas.erase(late.meas.begin(), late.meas.begin() + 5);
  const fs::path path = scratch("late.hlog");
  write_log(late, path);
  std::ostringstream log;
  replay::NodeReplayResult res;
  std::string error;
  ASSERT_TRUE(replay::replay_node_log("controller", rec.rc, path.string(), log, res, error)) << error;
  EXPECT_EQ(res.streams[0].compared, 0u);
  EXPECT_EQ(res.compared_until_s, 0.0);
  ASSERT_EQ(res.notes.size(), 1u);
  EXPECT_NE(res.notes[0].find("starts at state measurement 5"), std::string::npos) << res.notes[0];
  std::ostringstream text;
  replay::print_node_replay(res, text);
  EXPECT_NE(text.str().find("nothing compared"), std::string::npos) << text.str();
  EXPECT_EQ(text.str().find("identical"), std::string::npos) << text.str();
}

// Lockstep: a tick's telemetry the log lost (the controller answered with it) is a gap too.
TEST(NodeReplay, AMissingTelemetrySampleEndsTheComparisonThere) {
  const Recorded& rec = recorded();
  Recording gap = rec.r;
  const std::uint64_t t_ns = gap.tel[300].sim_time_ns();
  gap.tel.erase(gap.tel.begin() + 300);
  const fs::path path = scratch("telemetry-gap.hlog");
  write_log(gap, path);
  std::ostringstream log;
  replay::NodeReplayResult res;
  std::string error;
  ASSERT_TRUE(replay::replay_node_log("controller", rec.rc, path.string(), log, res, error)) << error;
  EXPECT_FALSE(res.diverged());
  EXPECT_EQ(res.compared_until_s, 1e-9 * static_cast<double>(t_ns));
  EXPECT_EQ(res.streams[0].compared, 300u);
  ASSERT_EQ(res.notes.size(), 1u);
  EXPECT_NE(res.notes[0].find("no ESC telemetry of t = 0.6 s (tick 300)"), std::string::npos) << res.notes[0];
}

// A controller restarted mid-run (its lifecycle back to configuring after running) starts
// afresh from whatever it heard first: compared up to the restart, said so, not a divergence.
TEST(NodeReplay, AControllerRestartSeenInTheLogEndsTheComparisonThere) {
  const Recorded& rec = recorded();
  std::vector<StateAt> states;
  std::uint32_t seq = 0;
  for (auto [state, after] : {std::pair{msg::NODE_CONFIGURING, 0},
                              {msg::NODE_READY, 0},
                              {msg::NODE_RUNNING, 1},
                              {msg::NODE_CONFIGURING, 700},
                              {msg::NODE_READY, 702}}) {
    msg::NodeState s;
    s.node("controller");
    s.state(state);
    s.seq(after == 700 ? seq = 0 : seq++);  // the restarted process counts from 0 again
    states.push_back({s, static_cast<std::size_t>(after)});
  }
  const fs::path path = scratch("restart.hlog");
  write_log(rec.r, path, states);
  std::ostringstream log;
  replay::NodeReplayResult res;
  std::string error;
  ASSERT_TRUE(replay::replay_node_log("controller", rec.rc, path.string(), log, res, error)) << error;
  EXPECT_FALSE(res.diverged());
  EXPECT_EQ(res.compared_until_s, 1e-9 * static_cast<double>(rec.r.meas[700].sim_time_ns()));
  EXPECT_EQ(res.streams[0].compared, 700u);
  ASSERT_EQ(res.notes.size(), 1u);
  EXPECT_NE(res.notes[0].find("controller restarted"), std::string::npos) << res.notes[0];

  // A restarted recorder re-delivers the last state (running): not a restart.
  const fs::path redelivered = scratch("redelivered.hlog");
  write_log(rec.r, redelivered, {states[0], states[1], states[2], {states[2].state, 800}});
  ASSERT_TRUE(replay::replay_node_log("controller", rec.rc, redelivered.string(), log, res, error)) << error;
  EXPECT_LT(res.compared_until_s, 0.0);
  EXPECT_EQ(res.streams[0].compared, rec.r.commands.size());
}

// The CLI mode on a log without attachments (format 1.0): the run directory's config.yaml
// and the airframe it names stand in, and say so. A code or configuration change that was
// not asked for (no --set) is an unexpected divergence: exit status 1, the report written.
TEST(NodeReplay, TheCommandOnARunDirectoryExitsZeroIdenticalAndOneOnADivergence) {
  const Recorded& rec = recorded();
  for (const bool changed : {false, true}) {
    const fs::path run = scratch(changed ? "run-changed" : "run-same");
    fs::create_directories(run);
    fs::copy_file(rec.log, run / "run.hlog", fs::copy_options::overwrite_existing);
    config::RunConfig rc = rec.rc;
    if (changed) rc.airframe_path = airframe_with_controller(rc, "k_p: 6.0", "k_p-cli.yaml");
    config::save_run_config(rc, (run / "config.yaml").string());
    replay::ReplayOptions o;
    o.run = run.string();
    o.node = "controller";
    o.run_dir = (run.string() + "-replay");
    std::ostringstream out, err;
    const int status = cli::run_node_replay(o, out, err);
    EXPECT_EQ(status, changed ? 1 : 0) << out.str() << err.str();
    EXPECT_EQ(out.str().find("identical: 1000 rotor commands") != std::string::npos, !changed) << out.str();
    EXPECT_NE(out.str().find("taken from the files beside it"), std::string::npos) << out.str();
    EXPECT_EQ(out.str().find("divergence over time") != std::string::npos, changed) << out.str();
    EXPECT_TRUE(fs::exists(fs::path(o.run_dir) / "node_replay.json"));
    EXPECT_TRUE(fs::exists(fs::path(o.run_dir) / "node_replay.html"));
  }
}

}  // namespace
