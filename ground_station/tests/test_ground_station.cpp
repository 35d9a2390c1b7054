// The ground station node in one process: on a MemoryBus, the test writes the other nodes'
// outputs; the run log the node writes, read back with the logs library's reader, holds
// every sample topic by topic, in order, the lifecycle (hil/node_state) among them.
#include <fastrtps/xmlparser/XMLProfileManager.h>
#include <gtest/gtest.h>

#include <unistd.h>
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>

#include "../../tests/scratch_dir.hpp"
#include "hil/ground_station/ground_station.hpp"
#include "hil/logs/cdr_payload.hpp"
#include "hil/logs/run_log_reader.hpp"
#include "hil/node/events.hpp"

using namespace hil;
using namespace std::chrono_literals;
using node::NodeName;
namespace t = node::topic;

namespace {

std::string fresh_dir(const std::string& name) {
  const auto dir = hil::test::fresh_dir("hil-ground-station-test", name);
  std::filesystem::create_directories(dir);
  return dir.string();
}

config::RunConfig run_config(const std::string& dir, config::Wiring wiring) {
  config::RunConfig rc;
  rc.run_dir = dir;
  rc.wiring = wiring;
  rc.ground_station = true;
  rc.manoeuvre = "hover";
  return rc;
}

// A run log as the reader gives it back: the samples of each topic in file order.
struct LogContents {
  std::map<std::string, std::vector<std::vector<std::uint8_t>>> samples;
  std::map<std::string, logs::SchemaRecord> schemas;
  std::vector<logs::EventRecord> events;
  bool closed = false;  // the index is there: closed cleanly
};

LogContents read_log(const std::string& path) {
  logs::RunLogReader r;
  r.open(path);
  LogContents c;
  std::map<std::uint16_t, std::string> names;
  logs::Record rec;
  while (r.next(rec)) {
    if (const auto* s = std::get_if<logs::SchemaRecord>(&rec.body)) {
      names[s->topic_id] = s->topic_name;
      c.schemas[s->topic_name] = *s;
    } else if (const auto* d = std::get_if<logs::DataRecord>(&rec.body)) {
      c.samples[names.at(d->topic_id)].emplace_back(d->payload.begin(), d->payload.end());
    } else if (const auto* e = std::get_if<logs::EventRecord>(&rec.body)) {
      c.events.push_back(*e);
    }
  }
  c.closed = r.stats().index_present;
  return c;
}

template <class Topic>
std::vector<typename Topic::Msg> decoded(const LogContents& c) {
  std::vector<typename Topic::Msg> out;
  const auto it = c.samples.find(Topic::name);
  if (it == c.samples.end()) return out;
  typename Topic::PubSub type;
  for (const auto& bytes : it->second) {
    out.emplace_back();
    EXPECT_TRUE(logs::deserialize_sample(type, bytes, out.back())) << Topic::name;
  }
  return out;
}

// An output port that also keeps what it wrote (what the log must hold).
template <class Topic>
struct Sent {
  explicit Sent(node::Ports& p) : out(p.output<Topic>()) {}
  void write(const typename Topic::Msg& m) {
    ASSERT_TRUE(out.write(m));
    sent.push_back(m);
  }
  node::Output<Topic>& out;
  std::vector<typename Topic::Msg> sent;
};

// The plant's and the controller's outputs in a SIL run (the ESCs are the plant's).
struct SilPeers {
  explicit SilPeers(node::MemoryBus& bus) : SilPeers(std::make_unique<node::Ports>(bus), std::make_unique<node::Ports>(bus)) {}
  explicit SilPeers(std::uint32_t domain)
      : SilPeers(std::make_unique<node::Ports>(domain, "plant"), std::make_unique<node::Ports>(domain, "controller")) {}
  SilPeers(std::unique_ptr<node::Ports> p, std::unique_ptr<node::Ports> c)
      : plant(std::move(p)),
        ctl(std::move(c)),
        plant_state(*plant, NodeName::kPlant),
        ctl_state(*ctl, NodeName::kController),
        vehicle(*plant),
        measurement(*plant),
        telemetry(*plant),
        command(*ctl),
        status(*ctl),
        plant_events(*plant, "plant"),
        ctl_events(*ctl, "controller") {}

  // One control tick at `k` ms: every topic once.
  void tick(std::uint32_t k) {
    const std::uint64_t ns = 1'000'000ull * k;
    msg::VehicleState v;
    v.sim_time_ns(ns);
    v.seq(k);
    v.p_W_m({0.01 * k, 0.0, 1.0});
    vehicle.write(v);
    msg::StateMeasurement m;
    m.sim_time_ns(ns);
    m.seq(k);
    m.valid(true);
    measurement.write(m);
    msg::EscTelemetry e;
    e.sim_time_ns(ns);
    e.seq(k);
    e.rotors().resize(4);
    e.rotors()[k % 4].omega_radps(100.0 + k);
    telemetry.write(e);
    msg::RotorCommand c;
    c.sim_time_ns(ns);
    c.seq(k);
    c.omega_cmd_radps({100.0, 101.0, 102.0, 103.0 + k});
    command.write(c);
    msg::ControllerStatus s;
    s.sim_time_ns(ns);
    s.seq(k);
    s.psi(0.001 * k);
    status.write(s);
  }

  std::unique_ptr<node::Ports> plant, ctl;
  node::Lifecycle plant_state, ctl_state;
  Sent<t::VehicleState> vehicle;
  Sent<t::StateMeasurement> measurement;
  Sent<t::EscTelemetry> telemetry;
  Sent<t::RotorCommand> command;
  Sent<t::ControllerStatus> status;
  node::Events plant_events, ctl_events;
};

std::vector<std::pair<std::string, msg::LifecycleState>> states(const LogContents& c) {
  std::vector<std::pair<std::string, msg::LifecycleState>> out;
  for (const auto& s : decoded<t::NodeState>(c)) out.emplace_back(s.node(), s.state());
  return out;
}

bool has_event(const LogContents& c, const std::string& node, const std::string& text) {
  for (const auto& e : c.events) {
    if (e.source_node == node && e.text == text) return true;
  }
  return false;
}

}  // namespace

// The ground station's inputs are the wiring table's: every topic with a publisher in the
// run (SIL: no CAN frames) and the node state; ready when every publisher matched.
TEST(GroundStation, RecordsTheTopicsTheWiringTableHasItTake) {
  node::MemoryBus bus;
  const auto rc = run_config(fresh_dir("wiring"), config::Wiring::kSil);
  const auto wiring = node::Wiring::of(rc);
  node::Ports ports(bus);
  node::Lifecycle lifecycle(ports, NodeName::kGroundStation);
  std::ostringstream log;
  ground_station::GroundStationNode gs(rc, wiring, ports, log);
  EXPECT_EQ(gs.topics(),
            (std::vector<std::string>{"hil/vehicle_state", "hil/state_measurement", "hil/rotor_command", "hil/esc_telemetry",
                                      "hil/controller_status", "hil/run_event", "hil/node_state"}));
  const std::string missing = node::unmatched(ports, wiring, NodeName::kGroundStation);
  EXPECT_NE(missing.find("hil/vehicle_state: 0 of 1 writers (plant)"), std::string::npos) << missing;
  EXPECT_NE(missing.find("hil/run_event: 0 of 2 writers (plant, controller)"), std::string::npos) << missing;
  SilPeers peers(bus);
  EXPECT_EQ(node::unmatched(ports, wiring, NodeName::kGroundStation), "");

  const auto hil_rc = run_config(fresh_dir("wiring_hil"), config::Wiring::kHil);
  node::MemoryBus hil_bus;
  node::Ports hil_ports(hil_bus);
  ground_station::GroundStationNode hil_gs(hil_rc, node::Wiring::of(hil_rc), hil_ports, log);
  const auto topics = hil_gs.topics();
  EXPECT_EQ(topics.size(), 8u);
  EXPECT_NE(std::find(topics.begin(), topics.end(), "hil/can_frames"), topics.end());
  EXPECT_NE(node::unmatched(hil_ports, node::Wiring::of(hil_rc), NodeName::kGroundStation)
                .find("hil/can_frames: 0 of 1 writers (can_bridge)"),
            std::string::npos);
}

TEST(GroundStation, TheLogHoldsEverySampleTopicByTopicInOrder) {
  node::MemoryBus bus;
  const auto rc = run_config(fresh_dir("record"), config::Wiring::kSil);
  node::Ports ports(bus);
  node::Lifecycle lifecycle(ports, NodeName::kGroundStation);
  std::ostringstream log;
  ground_station::GroundStationNode gs(rc, node::Wiring::of(rc), ports, log);
  SilPeers peers(bus);
  lifecycle.set(msg::NODE_READY, 0);
  peers.ctl_state.set(msg::NODE_READY, 0);
  peers.plant_state.set(msg::NODE_READY, 0);
  peers.plant_state.set(msg::NODE_RUNNING, 0);
  peers.plant_events.info(0, "start", "hover");
  auto now = node::Clock::time_point{} + 1h;
  for (std::uint32_t k = 0; k < 100; ++k) {
    peers.tick(k);
    if (k == 40) peers.ctl_events.warn(40'000'000, "saturated", "rotor 2 at its limit");
    if (k % 7 != 6) continue;
    const node::Wake w = gs.step(now);  // a batch, as after a 5 ms wait
    ASSERT_NE(w.on, nullptr);
    EXPECT_FALSE(w.on->wait(0ns)) << "the step took everything";
    now += 5ms;
  }
  peers.plant_state.set(msg::NODE_ENDED, 99'000'000);
  gs.end(now);
  EXPECT_EQ(log.str(), "");

  const LogContents c = read_log(rc.run_dir + "/run.hlog");
  EXPECT_TRUE(c.closed);
  EXPECT_EQ(decoded<t::VehicleState>(c), peers.vehicle.sent);
  EXPECT_EQ(decoded<t::StateMeasurement>(c), peers.measurement.sent);
  EXPECT_EQ(decoded<t::EscTelemetry>(c), peers.telemetry.sent);
  EXPECT_EQ(decoded<t::RotorCommand>(c), peers.command.sent);
  EXPECT_EQ(decoded<t::ControllerStatus>(c), peers.status.sent);
  const auto events = decoded<t::RunEvent>(c);
  ASSERT_EQ(events.size(), 2u);
  EXPECT_EQ(events[0].kind(), "start");
  EXPECT_EQ(events[1].kind(), "saturated");
  EXPECT_TRUE(has_event(c, "plant", "start: hover"));
  EXPECT_TRUE(has_event(c, "controller", "saturated: rotor 2 at its limit"));
  using S = std::pair<std::string, msg::LifecycleState>;
  EXPECT_EQ(states(c), (std::vector<S>{{"ground_station", msg::NODE_READY},
                                       {"controller", msg::NODE_READY},
                                       {"plant", msg::NODE_READY},
                                       {"plant", msg::NODE_RUNNING},
                                       {"plant", msg::NODE_ENDED}}));
  EXPECT_EQ(c.schemas.at("hil/node_state").type_name, "hil::msg::NodeState");
  EXPECT_NE(c.schemas.at("hil/node_state").definition.find("struct NodeState"), std::string::npos);
  EXPECT_NE(c.schemas.at("hil/vehicle_state").definition.find("struct VehicleState"), std::string::npos);

  EXPECT_EQ(gs.recorded(), 5u * 100 + 2 + 5);
  nlohmann::json j;
  gs.stats(j);
  EXPECT_EQ(j["recorded"], gs.recorded());
  EXPECT_EQ(j["recorded_per_topic"]["hil/rotor_command"], 100);
  EXPECT_EQ(j["recorded_per_topic"]["hil/node_state"], 5);
}

// A restarted ground station (a drill) appends to the run's log, says so in it, and the
// samples of both sessions read back in order.
TEST(GroundStation, ARestartAppendsToTheLogWithAWarning) {
  const auto rc = run_config(fresh_dir("append"), config::Wiring::kSil);
  std::vector<msg::RotorCommand> sent;
  for (int session = 0; session < 2; ++session) {
    node::MemoryBus bus;
    node::Ports ports(bus);
    std::ostringstream log;
    ground_station::GroundStationNode gs(rc, node::Wiring::of(rc), ports, log);
    EXPECT_EQ(log.str().find("ground station: appending to ") == 0, session == 1) << log.str();
    SilPeers peers(bus);
    for (std::uint32_t k = 0; k < 10; ++k) peers.tick(10 * static_cast<std::uint32_t>(session) + k);
    gs.step(node::Clock::now());
    gs.close_log();
    gs.close_log();  // idempotent
    sent.insert(sent.end(), peers.command.sent.begin(), peers.command.sent.end());
  }
  const LogContents c = read_log(rc.run_dir + "/run.hlog");
  EXPECT_TRUE(c.closed);
  EXPECT_EQ(decoded<t::RotorCommand>(c), sent);
  EXPECT_TRUE(has_event(c, "ground_station", "ground station restarted: samples published while it was down are missing"));
}

// The documents a re-run needs go into a new log (format 1.1 ATTACHMENT); an unreadable one is
// named in a WARNING; a restarted station adds only what the log lacks.
TEST(GroundStation, AttachesTheRunDocumentsOnceAndNamesAMissingOne) {
  auto rc = run_config(fresh_dir("attach"), config::Wiring::kSil);
  rc.airframe_path = rc.run_dir + "/my-airframe.yaml";
  std::ofstream(rc.airframe_path) << "name: x\n";
  // Session 0: no config.yaml yet. Session 1 (a restart): it exists now.
  for (int session = 0; session < 2; ++session) {
    if (session == 1) std::ofstream(rc.run_dir + "/config.yaml") << "seed: 5\n";
    node::MemoryBus bus;
    node::Ports ports(bus);
    std::ostringstream log;
    ground_station::GroundStationNode gs(rc, node::Wiring::of(rc), ports, log);
    gs.close_log();
  }
  logs::RunLogReader r;
  r.open(rc.run_dir + "/run.hlog");
  std::vector<std::pair<std::string, std::string>> attached;
  logs::Record rec;
  while (r.next(rec)) {
    if (const auto* a = std::get_if<logs::AttachmentRecord>(&rec.body)) attached.emplace_back(a->name, a->content);
  }
  ASSERT_EQ(attached.size(), 3u);
  EXPECT_EQ(attached[0], (std::pair<std::string, std::string>{"airframe.yaml", "name: x\n"}));
  EXPECT_EQ(attached[1].first, "version");
  EXPECT_EQ(attached[1].second.rfind("hil ", 0), 0u) << attached[1].second;
  EXPECT_NE(attached[1].second.find("\ngit "), std::string::npos) << attached[1].second;
  // The commit the program was built from (./hil test builds before it tests), not the one the
  // build directory was configured at.
  if (FILE* git = popen("git -C " HIL_SOURCE_DIR " describe --always --dirty 2>/dev/null", "r")) {
    char line[256] = {};
    const bool got = std::fgets(line, sizeof line, git) != nullptr;
    pclose(git);
    if (got) {
      EXPECT_EQ(attached[1].second.substr(attached[1].second.find("\ngit ") + 5), std::string(line)) << "rebuild first";
    }
  }
  EXPECT_EQ(attached[2], (std::pair<std::string, std::string>{"config.yaml", "seed: 5\n"}));  // on the restart
  const LogContents c = read_log(rc.run_dir + "/run.hlog");
  EXPECT_TRUE(
      has_event(c, "ground_station",
                "config.yaml not attached: '" + rc.run_dir + "/config.yaml' cannot be read (a re-run of this log needs it)"));
}

// Through the framework's runner: ready once the peers matched, still recording after the
// plant ended (it ends only when told), then the stats file and the log.
TEST(GroundStation, RunsUntilToldAndWritesItsStats) {
  node::MemoryBus bus;
  const auto rc = run_config(fresh_dir("runner"), config::Wiring::kSil);
  const auto wiring = node::Wiring::of(rc);
  node::Ports ports(bus);
  node::Lifecycle lifecycle(ports, NodeName::kGroundStation);
  std::ostringstream log;
  ground_station::GroundStationNode gs(rc, wiring, ports, log);
  SilPeers peers(bus);
  for (std::uint32_t k = 0; k < 20; ++k) peers.tick(k);
  peers.plant_state.set(msg::NODE_ENDED, 19'000'000);
  node::RunOptions o;
  o.run_dir = rc.run_dir;
  o.wiring = &wiring;
  o.lifecycle = &lifecycle;
  o.as = NodeName::kGroundStation;
  o.ends_with_plant = false;
  std::atomic<bool> stop{false}, returned{false};
  int exit_code = -1;
  // Only this thread touches the bus until it returns.
  std::thread runner([&] {
    exit_code = node::run_node(gs, ports, o, stop, log);
    returned = true;
  });
  std::this_thread::sleep_for(100ms);
  EXPECT_FALSE(returned) << "the ground station outlives the plant";
  stop = true;
  runner.join();
  EXPECT_EQ(exit_code, 0);
  std::ifstream in(rc.run_dir + "/ground_station_stats.json");
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j["recorded"], 5 * 20 + 3);
  EXPECT_EQ(j["recorded_per_topic"]["hil/vehicle_state"], 20);
  EXPECT_EQ(j["recorded_per_topic"]["hil/node_state"], 3);
  const LogContents c = read_log(rc.run_dir + "/run.hlog");
  EXPECT_EQ(decoded<t::VehicleState>(c), peers.vehicle.sent);
  using S = std::pair<std::string, msg::LifecycleState>;
  EXPECT_EQ(
      states(c),
      (std::vector<S>{{"plant", msg::NODE_ENDED}, {"ground_station", msg::NODE_READY}, {"ground_station", msg::NODE_RUNNING}}));
}

// On real DDS: the WaitSet wakes the node on data (samples gathering a few ms per wake-up)
// and every sample of the run reaches the log.
TEST(GroundStationDds, RecordsEverySamplePublishedOverDds) {
  // In a run every node is a process of its own; here three participants share one, and
  // Fast DDS 2.9 can deadlock when they assert their liveliness to each other in-process
  // (its writer liveliness protocol): have them talk over the transport, as processes do.
  eprosima::fastrtps::LibrarySettingsAttributes library;
  library.intraprocess_delivery = eprosima::fastrtps::INTRAPROCESS_OFF;
  eprosima::fastrtps::xmlparser::XMLProfileManager::library_settings(library);
  const std::uint32_t domain = 140 + static_cast<std::uint32_t>(getpid() % 30);  // 140-169: apart from test_dds and test_node
  const auto rc = run_config(fresh_dir("dds"), config::Wiring::kSil);
  const auto wiring = node::Wiring::of(rc);
  node::Ports ports(domain, "ground_station");
  node::Lifecycle lifecycle(ports, NodeName::kGroundStation);
  std::ostringstream log;
  ground_station::GroundStationNode gs(rc, wiring, ports, log);
  SilPeers peers(domain);
  node::RunOptions o;
  o.run_dir = rc.run_dir;
  o.wiring = &wiring;
  o.lifecycle = &lifecycle;
  o.as = NodeName::kGroundStation;
  o.ends_with_plant = false;
  o.match_timeout = 10s;
  std::atomic<bool> stop{false};
  int exit_code = -1;
  std::thread runner([&] { exit_code = node::run_node(gs, ports, o, stop, log); });
  struct Join {  // also when an assertion below returns early
    std::atomic<bool>& stop;
    std::thread& t;
    ~Join() {
      stop = true;
      if (t.joinable()) t.join();
    }
  } join{stop, runner};
  // The plant starts once the recorder is ready (every publisher matched its inputs) and
  // (as the framework has each node wait for its readers) the writers matched it too.
  const auto writers_matched = [](const node::Ports& p) {
    return std::all_of(p.all().begin(), p.all().end(),
                       [](const auto& port) { return !port->is_output() || port->matched() >= 1; });
  };
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  while ((peers.plant_state.peer(NodeName::kGroundStation) != msg::NODE_RUNNING || !writers_matched(*peers.plant) ||
          !writers_matched(*peers.ctl)) &&
         std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(5ms);
    peers.plant_state.poll();
  }
  ASSERT_EQ(peers.plant_state.peer(NodeName::kGroundStation), msg::NODE_RUNNING) << log.str();
  for (std::uint32_t k = 0; k < 300; ++k) {
    peers.tick(k);
    if (k % 50 == 0) std::this_thread::sleep_for(2ms);
  }
  peers.plant_events.info(300'000'000, "end", "done");
  peers.plant->flush(5s);
  peers.ctl->flush(5s);
  std::this_thread::sleep_for(50ms);
  stop = true;
  runner.join();
  EXPECT_EQ(exit_code, 0);
  // Nothing to report but the readiness.
  const std::string said = log.str();
  EXPECT_EQ(said.rfind("ground_station: ready after ", 0), 0u) << said;
  EXPECT_EQ(std::count(said.begin(), said.end(), '\n'), 1) << said;
  const LogContents c = read_log(rc.run_dir + "/run.hlog");
  EXPECT_TRUE(c.closed);
  EXPECT_EQ(decoded<t::VehicleState>(c), peers.vehicle.sent);
  EXPECT_EQ(decoded<t::StateMeasurement>(c), peers.measurement.sent);
  EXPECT_EQ(decoded<t::EscTelemetry>(c), peers.telemetry.sent);
  EXPECT_EQ(decoded<t::RotorCommand>(c), peers.command.sent);
  EXPECT_EQ(decoded<t::ControllerStatus>(c), peers.status.sent);
  EXPECT_TRUE(has_event(c, "plant", "end: done"));
  EXPECT_GE(decoded<t::NodeState>(c).size(), 1u);
}
