// The node framework: the wiring table against the topic flows of docs/architecture, typed
// ports in memory and on real DDS, the lifecycle state and the runner.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <csignal>
#include <fstream>
#include <sstream>
#include <thread>

#include "../../tests/scratch_dir.hpp"
#include "hil/node/in_process.hpp"
#include "hil/config/run_nodes.hpp"
#include "hil/node/events.hpp"
#include "hil/node/node.hpp"
#include "hil/node/progress.hpp"
#include "hil/node/testing.hpp"

using namespace hil;
using namespace std::chrono_literals;
using node::NodeName;

namespace {
node::NodeSet set(std::initializer_list<NodeName> ns) {
  node::NodeSet s = 0;
  for (NodeName n : ns) s |= node::bit(n);
  return s;
}
const node::Route& route(const node::Wiring& w, const char* topic) {
  for (const auto& r : w.routes()) {
    if (std::string(r.topic) == topic) return r;
  }
  throw std::runtime_error(std::string("no route for ") + topic);
}
}  // namespace

// The flows as DESIGN.md draws them: SIL, the plant runs the motors; HIL, the bridge carries
// commands to the ESCs and their telemetry back, which the plant also takes (its lockstep
// handshake); the ground station records every topic that has a publisher.
TEST(Wiring, SilAndHilTablesAreTheDesignFlows) {
  using enum NodeName;
  const auto sil = node::Wiring::of(config::Wiring::kSil, true);
  EXPECT_EQ(route(sil, "hil/rotor_command").publishers, set({kController}));
  EXPECT_EQ(route(sil, "hil/rotor_command").takers, set({kPlant, kGroundStation}));
  EXPECT_EQ(route(sil, "hil/esc_telemetry").publishers, set({kPlant}));
  EXPECT_EQ(route(sil, "hil/esc_telemetry").takers, set({kController, kGroundStation}));
  EXPECT_EQ(route(sil, "hil/can_frames").publishers, 0);
  EXPECT_EQ(route(sil, "hil/can_frames").takers, 0) << "nobody publishes CAN frames in SIL, so nobody waits for them";
  EXPECT_FALSE(sil.has(kCanBridge));
  const auto hil = node::Wiring::of(config::Wiring::kHil, true);
  EXPECT_EQ(route(hil, "hil/rotor_command").takers, set({kCanBridge, kGroundStation}));
  EXPECT_EQ(route(hil, "hil/esc_telemetry").publishers, set({kCanBridge}));
  EXPECT_EQ(route(hil, "hil/esc_telemetry").takers, set({kController, kPlant, kGroundStation}));
  EXPECT_EQ(route(hil, "hil/can_frames").takers, set({kGroundStation}));
  EXPECT_EQ(route(hil, "hil/run_event").publishers, set({kPlant, kController, kCanBridge}));
  EXPECT_EQ(hil.takers("hil/node_state"), 4);
  // Rotors on telemetry (ESCs not wired to the plant): the plant's motor models of them run
  // on the controller's command between the ESCs' reports.
  const auto unwired = node::Wiring::of(config::Wiring::kHil, true, false, true);
  EXPECT_EQ(route(unwired, "hil/rotor_command").takers, set({kCanBridge, kPlant, kGroundStation}));
  EXPECT_EQ(route(node::Wiring::of(config::Wiring::kSil, true, false, true), "hil/rotor_command").takers,
            set({kPlant, kGroundStation}));
  const auto alone = node::Wiring::of(config::Wiring::kSil, false);
  EXPECT_EQ(route(alone, "hil/vehicle_state").takers, 0);
  EXPECT_EQ(alone.takers("hil/state_measurement"), 1);
  EXPECT_EQ(node::names(set({kController, kGroundStation})), "controller, ground_station");
}

// Recording a replay: the ground station alone, taking every topic the run had, from
// whoever plays it (no publisher awaited: a play may hold only some topics).
TEST(Wiring, AReplaysGroundStationTakesTheRunsTopicsAndWaitsForNoPublisher) {
  using enum NodeName;
  const auto replay = node::Wiring::of(config::Wiring::kHil, true, true);
  EXPECT_EQ(replay.nodes(), set({kGroundStation}));
  for (const char* topic : {"hil/vehicle_state", "hil/rotor_command", "hil/esc_telemetry", "hil/can_frames", "hil/run_event"}) {
    EXPECT_TRUE(replay.takes(kGroundStation, topic)) << topic;
    EXPECT_EQ(replay.publishers(topic), 0) << topic;
    EXPECT_EQ(replay.takers(topic), 1) << topic << ": only the recorder";
  }
  EXPECT_FALSE(node::Wiring::of(config::Wiring::kSil, true, true).takes(kGroundStation, "hil/can_frames"))
      << "a SIL run has no CAN frames to record";
}

TEST(Ports, InMemoryOutputsReachEveryInputOfTheirTopic) {
  node::MemoryBus bus;
  node::Ports a(bus), b(bus), c(bus);
  auto& out = a.output<node::topic::RotorCommand>();
  auto& in1 = b.input<node::topic::RotorCommand>();
  auto& in2 = c.input<node::topic::RotorCommand>();
  auto& other = c.input<node::topic::StateMeasurement>();
  EXPECT_EQ(out.matched(), 2);
  EXPECT_EQ(in1.matched(), 1);
  msg::RotorCommand m;
  m.seq(7);
  EXPECT_TRUE(out.write(m));
  msg::RotorCommand got;
  ASSERT_TRUE(in1.take(got));
  EXPECT_EQ(got.seq(), 7u);
  EXPECT_FALSE(in1.take(got));
  EXPECT_TRUE(in2.wait(0ns));
  ASSERT_TRUE(in2.take(got));
  msg::StateMeasurement s;
  EXPECT_FALSE(other.take(s));
  EXPECT_EQ(a.published()["hil/rotor_command"], 1);
}

TEST(Ports, UnmatchedNamesTheMissingPeers) {
  node::MemoryBus bus;
  node::Ports ctl(bus);
  ctl.output<node::topic::RotorCommand>();
  ctl.input<node::topic::StateMeasurement>();
  const auto w = node::Wiring::of(config::Wiring::kHil, true);
  EXPECT_EQ(node::unmatched(ctl, w, NodeName::kController),
            "hil/rotor_command: 0 of 2 readers (can_bridge, ground_station); hil/state_measurement: 0 of 1 writers (plant)");
  node::Ports bridge(bus), gs(bus), plant(bus);
  bridge.input<node::topic::RotorCommand>();
  gs.input<node::topic::RotorCommand>();
  plant.output<node::topic::StateMeasurement>();
  EXPECT_EQ(node::unmatched(ctl, w, NodeName::kController), "");
}

// The lifecycle is a state: a node that joins late (a restarted controller) learns where
// every peer is from the retained samples, not from an event it may have missed.
TEST(Lifecycle, ALateJoinerLearnsEveryPeersState) {
  node::MemoryBus bus;
  node::Ports p(bus), g(bus);
  node::Lifecycle plant(p, NodeName::kPlant), gs(g, NodeName::kGroundStation);
  gs.set(msg::NODE_READY, 0);
  plant.set(msg::NODE_RUNNING, 0);
  node::Ports c(bus);
  node::Lifecycle ctl(c, NodeName::kController);
  ctl.poll();
  EXPECT_EQ(ctl.peer(NodeName::kPlant), msg::NODE_RUNNING);
  std::string why;
  EXPECT_TRUE(ctl.ready(node::bit(NodeName::kPlant) | node::bit(NodeName::kGroundStation), why));
  EXPECT_FALSE(ctl.ready(node::bit(NodeName::kCanBridge), why));
  EXPECT_EQ(why, "can_bridge not ready");
  EXPECT_FALSE(ctl.plant_done());
  plant.set(msg::NODE_ENDED, 5);
  ctl.poll();
  EXPECT_TRUE(ctl.plant_done());
}

namespace {
// Counts to `n` on its own clock, one count per 10 ms; `ready` once `gate` is set.
class Counter final : public node::Node {
 public:
  Counter(node::Ports& p, int n, const bool& gate) : out_(p.output<node::topic::RotorCommand>()), n_(n), gate_(gate) {}
  std::string name() const override { return "counter"; }
  bool ready(std::string& why) const override {
    why = "gate closed";
    return gate_;
  }
  node::Wake step(node::Clock::time_point now) override {
    if (next_ == node::Clock::time_point{} || now >= next_) {
      msg::RotorCommand m;
      m.seq(static_cast<std::uint32_t>(count_++));
      out_.write(m);
      next_ = now + 10ms;
    }
    return {nullptr, next_ - now};
  }
  bool done() const override { return count_ >= n_; }
  void stats(nlohmann::json& j) const override { j["count"] = count_; }

 private:
  node::Output<node::topic::RotorCommand>& out_;
  int n_, count_ = 0;
  const bool& gate_;
  node::Clock::time_point next_{};
};
}  // namespace

TEST(Harness, SimulatedClockJumpsToTheNextWake) {
  node::MemoryBus bus;
  node::Ports p(bus);
  bool gate = true;
  Counter c(p, 100, gate);
  node::testing::Harness h(bus);
  h.add(c);
  const auto t0 = h.now();
  const auto wall0 = std::chrono::steady_clock::now();
  ASSERT_TRUE(h.run([&] { return c.done(); }, 10s));
  EXPECT_NEAR(std::chrono::duration<double>(h.now() - t0).count(), 0.99, 0.001);
  EXPECT_LT(std::chrono::steady_clock::now() - wall0, 100ms) << "a simulated second costs no wall time";
}

TEST(Runner, NotReadyWithinTheTimeoutExitsThreeAndSaysWhy) {
  node::MemoryBus bus;
  node::Ports p(bus);
  bool gate = false;
  Counter c(p, 1, gate);
  node::RunOptions o;
  o.match_timeout = 0s;
  std::atomic<bool> stop{false};
  std::ostringstream log;
  EXPECT_EQ(node::run_node(c, p, o, stop, log), 3);
  EXPECT_EQ(log.str(), "counter: not ready within 0 s: gate closed\n");
}

TEST(Runner, RunsToDoneAndWritesStats) {
  node::MemoryBus bus;
  node::Ports p(bus);
  bool gate = true;
  Counter c(p, 3, gate);
  node::RunOptions o;
  o.run_dir = hil::test::scratch_dir("hil-node-test").string();
  std::atomic<bool> stop{false};
  std::ostringstream log;
  EXPECT_EQ(node::run_node(c, p, o, stop, log), 0);
  std::ifstream in(o.run_dir + "/counter_stats.json");
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j["count"], 3);
  EXPECT_EQ(j["published"]["hil/rotor_command"], 3);
  EXPECT_EQ(j["exit_code"], 0);
}

namespace {
// Writes down the lifecycle calls it gets; ready after its third prepare; on its fifth step
// it fails as a node does whose peer went silent. Its simulated time is 10 ms a step.
class Recorder final : public node::Node {
 public:
  explicit Recorder(node::Ports& p) : events_(p, "recorder") {}
  std::string name() const override { return "recorder"; }
  void configure(node::Clock::time_point) override { calls += "configure "; }
  void prepare(node::Clock::time_point) override {
    ++prepared_;
    calls += "prepare ";
  }
  bool ready(std::string& why) const override {
    why = "prepared " + std::to_string(prepared_) + " of 3 times";
    return prepared_ >= 3;
  }
  void activate(node::Clock::time_point) override { calls += "activate "; }
  node::Wake step(node::Clock::time_point) override {
    calls += "step ";
    if (++steps_ == 5) fail("peer_silent", "no answer for 2 s");
    return {nullptr, 20ms};
  }
  bool done() const override { return false; }
  void end(node::Clock::time_point) override { calls += "end"; }
  std::uint64_t sim_time_ns() const override { return static_cast<std::uint64_t>(steps_) * 10'000'000; }
  node::Events* events() override { return &events_; }
  std::string calls;

 private:
  node::Events events_;
  int prepared_ = 0, steps_ = 0;
};
}  // namespace

// The lifecycle hooks in their order (configure once, prepare until ready, activate once
// before the first step); a failure ends the run after its step with the node's error
// event, a line in its log and exit status 3, in its stats too.
TEST(Runner, CallsTheHooksInOrderAndEndsAFailedNodeWithStatusThree) {
  node::MemoryBus bus;
  node::Ports p(bus), watcher(bus);
  auto& events = watcher.input<node::topic::RunEvent>();
  Recorder r(p);
  node::RunOptions o;
  o.run_dir = hil::test::scratch_dir("hil-node-test").string();
  std::atomic<bool> stop{false};
  std::ostringstream log;
  EXPECT_EQ(node::run_node(r, p, o, stop, log), 3);
  EXPECT_EQ(r.calls, "configure prepare prepare prepare activate step step step step step end");
  const auto e = events.take_all();
  ASSERT_EQ(e.size(), 1u);
  EXPECT_EQ(std::string(e[0].kind()), "peer_silent");
  EXPECT_EQ(std::string(e[0].text()), "no answer for 2 s");
  EXPECT_EQ(e[0].severity(), msg::EVENT_ERROR);
  EXPECT_EQ(e[0].sim_time_ns(), 50'000'000u);
  EXPECT_NE(log.str().find("recorder: peer_silent at t = 0.05 s: no answer for 2 s, stopping\n"), std::string::npos) << log.str();
  std::ifstream in(o.run_dir + "/recorder_stats.json");
  EXPECT_EQ(nlohmann::json::parse(in)["exit_code"], 3);
}

namespace {
// A controller that takes the plant's measurements: it listens while they have no writer,
// and on its third listen the plant appears (its port is made then).
class Listener final : public node::Node {
 public:
  Listener(node::MemoryBus& bus, node::Ports& p) : bus_(bus) { p.input<node::topic::StateMeasurement>(); }
  std::string name() const override { return "listener"; }
  void listen(node::Clock::time_point) override {
    calls += "listen ";
    if (++listened_ == 3) {
      plant_ = std::make_unique<node::Ports>(bus_);
      plant_->output<node::topic::StateMeasurement>();
    }
  }
  void prepare(node::Clock::time_point) override { calls += "prepare "; }
  node::Wake step(node::Clock::time_point) override {
    calls += "step";
    stepped_ = true;
    return {nullptr, 1ms};
  }
  bool done() const override { return stepped_; }
  std::string calls;

 private:
  node::MemoryBus& bus_;
  std::unique_ptr<node::Ports> plant_;
  int listened_ = 0;
  bool stepped_ = false;
};
}  // namespace

// Until its ports match, a node listens (the bridge reads its bus) and is not prepared (the
// bridge's discovery waits for DDS); once they match, it is prepared, and runs.
TEST(Runner, ANodeListensUntilItsPortsMatchThenPrepares) {
  node::MemoryBus bus;
  node::Ports p(bus);
  Listener l(bus, p);
  const auto wiring = node::Wiring::of(config::Wiring::kSil, false);
  node::RunOptions o;
  o.wiring = &wiring;
  o.as = NodeName::kController;
  o.ends_with_plant = false;
  o.match_timeout = 2s;  // a node that never listens waits for the plant in vain
  std::atomic<bool> stop{false};
  std::ostringstream log;
  EXPECT_EQ(node::run_node(l, p, o, stop, log), 0) << log.str();
  EXPECT_EQ(l.calls, "listen listen listen prepare step");
}

// The progress pipe (node/progress.hpp): whole 16-byte records, the newest one read; a full
// pipe never blocks the node: what it cannot take is dropped and counted.
TEST(Progress, RecordsArriveWholeAndAFullPipeDropsWithoutBlocking) {
  int fds[2];
  ASSERT_EQ(pipe(fds), 0);
  ASSERT_EQ(fcntl(fds[1], F_SETPIPE_SZ, 4096), 4096);  // room for 256 records
  node::ProgressWriter w(fds[1]);
  node::ProgressReader r(fds[0]);
  fcntl(fds[0], F_SETFL, fcntl(fds[0], F_GETFL) | O_NONBLOCK);
  EXPECT_FALSE(r.poll().has_value());
  for (std::uint64_t k = 1; k <= 300; ++k) w.report({k * 1000, k});
  EXPECT_EQ(w.dropped(), 44u);
  ASSERT_TRUE(r.poll().has_value());
  EXPECT_EQ(r.poll()->sim_ns, 256'000u);
  EXPECT_EQ(r.poll()->wall_ns, 256u);
  // A record written by hand in two halves (as a reader may see it) is taken once whole.
  const node::ProgressReport half{7, 8};
  ASSERT_EQ(write(fds[1], &half, 8), 8);
  EXPECT_EQ(r.poll()->sim_ns, 256'000u);
  ASSERT_EQ(write(fds[1], reinterpret_cast<const char*>(&half) + 8, 8), 8);
  EXPECT_EQ(r.poll()->sim_ns, 7u);
  EXPECT_EQ(r.poll()->wall_ns, 8u);
  close(fds[0]);
  const auto old_handler = std::signal(SIGPIPE, SIG_IGN);  // as the node processes
  w.report({1, 1});  // the reader has gone: dropped and counted, the writer goes on
  std::signal(SIGPIPE, old_handler);
  EXPECT_EQ(w.dropped(), 45u);
  close(fds[1]);
}

// The framework reports a running node's simulated time on its progress pipe.
TEST(Runner, ReportsTheNodesSimulatedTimeOnTheProgressPipe) {
  int fds[2];
  ASSERT_EQ(pipe(fds), 0);
  fcntl(fds[0], F_SETFL, fcntl(fds[0], F_GETFL) | O_NONBLOCK);
  node::MemoryBus bus;
  node::Ports p(bus);
  Recorder r(p);  // 5 steps of 20 ms: at least two reports 50 ms apart
  node::RunOptions o;
  o.progress_fd = fds[1];
  std::atomic<bool> stop{false};
  std::ostringstream log;
  node::run_node(r, p, o, stop, log);
  node::ProgressReader reader(fds[0]);
  ASSERT_TRUE(reader.poll().has_value());
  EXPECT_GE(reader.poll()->sim_ns, 20'000'000u);
  EXPECT_LE(reader.poll()->sim_ns, 50'000'000u);
  EXPECT_GT(reader.poll()->wall_ns, 0u);
  close(fds[0]);
  close(fds[1]);
}

// On real DDS: the node state is TRANSIENT_LOCAL, so a participant that comes later still
// gets the last state of one that published before it existed.
TEST(LifecycleDds, ALateParticipantGetsTheLastState) {
  const std::uint32_t domain =
      170 + static_cast<std::uint32_t>(getpid() % 30);  // 170-199: apart from test_dds and test_ground_station
  node::Ports p(domain, "plant");
  node::Lifecycle plant(p, NodeName::kPlant);
  plant.set(msg::NODE_READY, 0);
  plant.set(msg::NODE_RUNNING, 0);
  node::Ports c(domain, "controller");
  node::Lifecycle ctl(c, NodeName::kController);
  const auto deadline = std::chrono::steady_clock::now() + 5s;
  while (ctl.peer(NodeName::kPlant) != msg::NODE_RUNNING && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(5ms);
    ctl.poll();
  }
  EXPECT_EQ(ctl.peer(NodeName::kPlant), msg::NODE_RUNNING);
  // Each participant's own state writer matches its own reader as well (the wiring table
  // counts every node, itself included, as a taker of hil/node_state).
  EXPECT_EQ(p.all()[0]->matched(), 2);
}

// Intruders (issue 16): on a topic the wiring gives one publisher, a writer of another
// participant name, or of a second participant with the owner's name, is named; a restart
// the run makes on purpose, topics with several publishers, topics the node does not take
// and participants still being discovered are not intruders.
TEST(Intruders, ASecondWriterOfAOneOwnerTopicIsNamed) {
  const node::Wiring w = node::Wiring::of(config::Wiring::kSil, true);
  const std::vector<std::string> plant_inputs = {"hil/rotor_command", "hil/node_state"};
  std::vector<hil::dds::RemoteWriter> writers = {{"hil/rotor_command", "controller", "aa"},
                                            {"hil/controller_status", "controller", "aa"},
                                            {"hil/node_state", "controller", "aa"},
                                            {"hil/node_state", "ground_station", "bb"}};
  EXPECT_EQ(node::intruders(writers, plant_inputs, w, 0), "");
  writers.push_back({"hil/rotor_command", "controller", "cc"});
  writers.push_back({"hil/node_state", "controller", "cc"});
  EXPECT_EQ(node::intruders(writers, plant_inputs, w, 0),
            "hil/rotor_command (owner: controller): a second participant named 'controller' (GUID prefix cc)");
  EXPECT_EQ(node::intruders(writers, plant_inputs, w, set({NodeName::kController})), "") << "a drill's restart";
  writers.push_back({"hil/rotor_command", "rogue", "dd"});
  writers.push_back({"hil/rotor_command", "", "ee"});  // its participant not discovered yet
  EXPECT_EQ(node::intruders(writers, plant_inputs, w, set({NodeName::kController})),
            "hil/rotor_command (owner: controller): a writer of participant 'rogue' (GUID prefix dd)");
  EXPECT_EQ(node::intruders(writers, {"hil/state_measurement"}, w, 0), "") << "not a topic the node takes";
  // A replay's recorder: the player's topics have no owner, and neither has the node state.
  const node::Wiring replay = node::Wiring::of(config::Wiring::kSil, true, true);
  EXPECT_EQ(node::intruders({{"hil/rotor_command", "replay", "ff"}, {"hil/node_state", "replay", "ff"}},
                            {"hil/rotor_command", "hil/node_state"}, replay, 0),
            "");
}

// On real DDS, discovery tells each participant who else writes what, by participant name.
TEST(IntrudersDds, DiscoveryNamesTheOtherParticipantsWriters) {
  const std::uint32_t domain = 170 + static_cast<std::uint32_t>((getpid() + 15) % 30);  // as LifecycleDds
  node::Ports plant(domain, "plant");
  node::Ports rogue(domain, "rogue");
  rogue.output<node::topic::RotorCommand>();
  const auto deadline = std::chrono::steady_clock::now() + 5s;
  auto rogue_writer = [&] {
    for (const hil::dds::RemoteWriter& w : plant.discovered()->snapshot()) {
      if (w.topic == "hil/rotor_command" && w.participant == "rogue") return true;
    }
    return false;
  };
  while (!rogue_writer() && std::chrono::steady_clock::now() < deadline) std::this_thread::sleep_for(5ms);
  EXPECT_TRUE(rogue_writer());
  for (const hil::dds::RemoteWriter& w : rogue.discovered()->snapshot()) EXPECT_NE(w.participant, "rogue") << "its own writers";
}

// The identities of DDS Security follow what each node publishes: the plant publishes ESC
// telemetry in SIL (its motor models) but not in HIL (the bridge does), so it has one
// identity per wiring; the others one each; the bridge is in HIL runs only.
TEST(Wiring, SecurityIdentitiesSplitWhatANodePublishesDifferently) {
  using hil::config::Wiring;
  EXPECT_EQ(node::security_identity(NodeName::kPlant, Wiring::kSil), "plant-sil");
  EXPECT_EQ(node::security_identity(NodeName::kPlant, Wiring::kHil), "plant-hil");
  EXPECT_EQ(node::security_identity(NodeName::kController, Wiring::kHil), "controller");
  EXPECT_EQ(node::security_identity(NodeName::kGroundStation, Wiring::kSil), "ground_station");
  EXPECT_EQ(node::security_identity(NodeName::kCanBridge, Wiring::kSil), "");
  const auto hil_plant = node::grant_of_identity("plant-hil");
  ASSERT_TRUE(hil_plant);
  EXPECT_EQ(std::count(hil_plant->publish.begin(), hil_plant->publish.end(), "hil/esc_telemetry"), 0);
  EXPECT_EQ(std::count(hil_plant->subscribe.begin(), hil_plant->subscribe.end(), "hil/esc_telemetry"), 1);
  EXPECT_FALSE(node::grant_of_identity("replay"));
}

// node::InProcessRun: a whole run's nodes in one process (the --in-process lane).
namespace {
// As the plant: sends tick k and waits for its answer; a peer silent for 2 s ends it (exit 3).
class Pinger final : public node::Node {
 public:
  Pinger(node::Ports& p, int ticks)
      : out_(p.output<node::topic::VehicleState>()), in_(p.input<node::topic::RotorCommand>()), ticks_(ticks) {}
  std::string name() const override { return "plant"; }
  node::Wake step(node::Clock::time_point now) override {
    if (!waiting_) {
      msg::VehicleState s;
      s.seq(static_cast<std::uint32_t>(answered_));
      out_.write(s);
      waiting_ = true;
      since_ = now;
    }
    msg::RotorCommand c;
    while (in_.take(c)) {
      if (c.seq() != static_cast<std::uint32_t>(answered_)) continue;
      waiting_ = false;
      if (++answered_ == ticks_) done_ = true;
      return {};
    }
    if (now - since_ > 2s) fail("peer_silent", "no answer for 2 s");
    return {&in_, 100ms};
  }
  bool done() const override { return done_; }
  int answered_ = 0;

 private:
  node::Output<node::topic::VehicleState>& out_;
  node::Input<node::topic::RotorCommand>& in_;
  const int ticks_;
  bool waiting_ = false, done_ = false;
  node::Clock::time_point since_{};
};

// As the controller: answers every sample (unless mute); never done by itself.
class Ponger final : public node::Node {
 public:
  Ponger(node::Ports& p, bool mute)
      : in_(p.input<node::topic::VehicleState>()), out_(p.output<node::topic::RotorCommand>()), mute_(mute) {}
  std::string name() const override { return "controller"; }
  node::Wake step(node::Clock::time_point) override {
    msg::VehicleState s;
    while (in_.take(s)) {
      msg::RotorCommand c;
      c.seq(s.seq());
      if (!mute_) out_.write(c);
    }
    return {&in_, 50ms};
  }
  bool done() const override { return false; }

 private:
  node::Input<node::topic::VehicleState>& in_;
  node::Output<node::topic::RotorCommand>& out_;
  const bool mute_;
};

struct PingPong {
  node::MemoryBus bus;
  node::Ports observer{bus};
  node::Input<node::topic::NodeState>& states = observer.input<node::topic::NodeState>();
  node::Ports plant_ports{bus}, controller_ports{bus};
  node::Lifecycle plant_state{plant_ports, NodeName::kPlant}, controller_state{controller_ports, NodeName::kController};
  std::string dir = hil::test::scratch_dir("hil-node-test").string();
  node::InProcessRun run{bus, dir};
};
}  // namespace

TEST(InProcessRun, StepsTheNodesThroughTheirLifecycleToTheEnd) {
  PingPong r;
  Pinger plant(r.plant_ports, 500);
  Ponger controller(r.controller_ports, false);
  r.run.add(plant, r.plant_ports, r.plant_state, NodeName::kPlant, true, std::cerr);
  r.run.add(controller, r.controller_ports, r.controller_state, NodeName::kController, true, std::cerr);
  std::atomic<bool> stop{false};
  const node::InProcessRun::Result res = r.run.run(stop, 1h);
  ASSERT_TRUE(res.ready) << res.not_ready;
  EXPECT_EQ(res.exit_codes, (std::vector<int>{0, 0}));
  EXPECT_EQ(plant.answered_, 500);
  // The controller ends because the plant (the run's clock) has ended, as a follower process does.
  const std::vector<msg::NodeState> all = r.states.take_all();
  std::string plant_states, controller_states;
  for (const msg::NodeState& s : all) {
    std::string& out = s.node() == "plant" ? plant_states : controller_states;
    out += (out.empty() ? "" : " ") + std::to_string(static_cast<int>(s.state()));
  }
  const std::string expected = std::to_string(static_cast<int>(msg::NODE_READY)) + " " +
                               std::to_string(static_cast<int>(msg::NODE_RUNNING)) + " " +
                               std::to_string(static_cast<int>(msg::NODE_ENDED));
  EXPECT_EQ(plant_states, expected);
  EXPECT_EQ(controller_states, expected);
  EXPECT_TRUE(std::ifstream(r.dir + "/plant_stats.json").good());
  EXPECT_TRUE(std::ifstream(r.dir + "/controller_stats.json").good());
}

TEST(InProcessRun, ASilentPeerTimesOutOnTheSimulatedClock) {
  PingPong r;
  Pinger plant(r.plant_ports, 10);
  Ponger controller(r.controller_ports, true);
  r.run.add(plant, r.plant_ports, r.plant_state, NodeName::kPlant, true, std::cerr);
  r.run.add(controller, r.controller_ports, r.controller_state, NodeName::kController, true, std::cerr);
  std::atomic<bool> stop{false};
  const auto t0 = r.run.now();
  const auto wall0 = std::chrono::steady_clock::now();
  const node::InProcessRun::Result res = r.run.run(stop, 1h);
  EXPECT_EQ(res.exit_codes, (std::vector<int>{3, 0}));
  EXPECT_GT(r.run.now() - t0, 2s);
  EXPECT_LT(std::chrono::steady_clock::now() - wall0, 1s) << "2 s of a silent peer cost no wall time";
}

// The run's processes (config/run_nodes.hpp) and the DDS nodes of the wiring table name the
// same nodes: every DDS row is a NodeName and every NodeName a DDS row; the ESCs are bus
// nodes only, named escN (1-based, canonical).
TEST(RunNodes, TheRegistryAndTheWiringTableNameTheSameDdsNodes) {
  int dds_rows = 0;
  for (const config::RunNode& n : config::kRunNodes) {
    EXPECT_EQ(node::node_named(n.name).has_value(), n.dds) << n.name;
    dds_rows += n.dds ? 1 : 0;
  }
  EXPECT_EQ(dds_rows, node::kNodeNames);
  ASSERT_NE(config::run_node("esc3"), nullptr);
  EXPECT_STREQ(config::run_node("esc3")->name, "esc");
  EXPECT_EQ(config::esc_rotor("esc12"), 12);
  EXPECT_EQ(config::run_node("esc03"), nullptr);
  EXPECT_EQ(config::run_node("esc0"), nullptr);
  EXPECT_EQ(config::run_node("escx"), nullptr);
  EXPECT_STREQ(config::run_node("escs")->executable, "hil-virtual-esc");
  EXPECT_EQ(config::run_nodes_with(&config::RunNode::may_be_remote), "controller, can_bridge or ground_station");
  EXPECT_TRUE(config::run_node("can_bridge")->on_can_bus && config::run_node("can_bridge")->stops_the_clock);
}
