// Node replay (docs/replay.md, "Node replay"): one node fed its recorded inputs, open loop, on
// a MemoryBus with a simulated clock, and its outputs compared byte for byte with the recorded
// ones (node_replay.hpp). The command (`hil replay RUN --node`) is cli/node_replay_command.cpp.
#include "hil/replay/node_replay.hpp"

#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>
#include <ostream>
#include <sstream>

#include "hil/config/airframe_file.hpp"
#include "hil/controller/controller_node.hpp"
#include "hil/controller/telemetry_rule.hpp"
#include "hil/logs/cdr_payload.hpp"
#include "hil/logs/fields.hpp"
#include "hil/logs/run_log_reader.hpp"
#include "hil/node/node.hpp"
#include "hil/node/topics.hpp"
#include "hil/plant/plant_node.hpp"

namespace hil::replay {

using node::Clock;
using namespace std::chrono_literals;

namespace {

// ---------------------------------------------------------------------------------------
// The log, by topic: every sample decoded, with its recorded bytes and receive time.

template <class Topic>
struct Samples {
  std::vector<typename Topic::Msg> msg;
  std::vector<std::vector<std::uint8_t>> bytes;
  std::vector<std::int64_t> recv_ns;
};

struct LogContents {
  Samples<node::topic::StateMeasurement> measurements;
  Samples<node::topic::EscTelemetry> telemetry;
  Samples<node::topic::RotorCommand> commands;
  Samples<node::topic::ControllerStatus> status;
  Samples<node::topic::VehicleState> truth;
  Samples<node::topic::RunEvent> events;
  Samples<node::topic::NodeState> node_states;
  std::uint64_t malformed = 0;  // DATA records of a known topic that did not deserialize
  logs::ReadStats stats;
};

template <class Topic>
void add_sample(Samples<Topic>& s, const logs::DataRecord& d, std::uint64_t& malformed) {
  static typename Topic::PubSub type;
  typename Topic::Msg m;
  if (!logs::deserialize_sample(type, d.payload, m)) {
    ++malformed;
    return;
  }
  s.msg.push_back(std::move(m));
  s.bytes.emplace_back(d.payload.begin(), d.payload.end());
  s.recv_ns.push_back(d.recv_time_ns);
}

bool read_log(const std::string& path, LogContents& log, std::string& error) {
  logs::RunLogReader reader;
  try {
    reader.open(path);
  } catch (const std::exception& e) {
    error = e.what();
    return false;
  }
  std::map<std::uint16_t, std::string> topic_of;  // topic id -> name
  logs::Record r;
  while (reader.next(r)) {
    if (const auto* s = std::get_if<logs::SchemaRecord>(&r.body)) {
      topic_of[s->topic_id] = s->topic_name;
      continue;
    }
    const auto* d = std::get_if<logs::DataRecord>(&r.body);
    if (d == nullptr) continue;
    const auto it = topic_of.find(d->topic_id);
    if (it == topic_of.end()) continue;
    const std::string& t = it->second;
    if (t == node::topic::StateMeasurement::name) add_sample(log.measurements, *d, log.malformed);
    if (t == node::topic::EscTelemetry::name) add_sample(log.telemetry, *d, log.malformed);
    if (t == node::topic::RotorCommand::name) add_sample(log.commands, *d, log.malformed);
    if (t == node::topic::ControllerStatus::name) add_sample(log.status, *d, log.malformed);
    if (t == node::topic::VehicleState::name) add_sample(log.truth, *d, log.malformed);
    if (t == node::topic::RunEvent::name) add_sample(log.events, *d, log.malformed);
    if (t == node::topic::NodeState::name) add_sample(log.node_states, *d, log.malformed);
  }
  log.stats = reader.stats();
  return true;
}

// ---------------------------------------------------------------------------------------
// Comparison: a message's numbers through its field table (hil/logs/fields.hpp), each named
// as the report names it (p_W_m[0], rotors[2].omega_radps) and in a report channel (-1:
// none): the field a channel is named after (p_W_m), or a rotor's value in the stream's unit.

struct Field {
  std::string name;
  double value;
  int channel;
};

template <class Msg, class F>
void put_field(std::vector<Field>& out, const std::string& name, const F& f, const Msg& m, int channel) {
  const std::vector<double> v = logs::fields::numbers(f, m);
  if (f.shape == logs::fields::Shape::kScalar) {
    for (const double x : v) out.push_back({name, x, channel});
    return;
  }
  for (std::size_t i = 0; i < v.size(); ++i) out.push_back({name + "[" + std::to_string(i) + "]", v[i], channel});
}

template <class Msg>
std::vector<Field> fields(const Msg& m, const std::vector<std::string>& channels, const std::string& unit) {
  using T = logs::fields::Table<Msg>;
  std::vector<Field> out;
  for (const auto& f : T::fields) {
    const auto c = std::find(channels.begin(), channels.end(), f.name);
    put_field(out, f.name, f, m, c == channels.end() ? -1 : static_cast<int>(c - channels.begin()));
  }
  if constexpr (logs::fields::kHasItems<Msg>) {
    const auto& items = T::items(m);
    out.push_back({std::string(T::items_name) + ".size", static_cast<double>(items.size()), -1});
    for (std::size_t i = 0; i < items.size(); ++i) {
      const std::string k = std::string(T::items_name) + "[" + std::to_string(i) + "]";
      for (const auto& f : T::item_fields) {
        const int channel = !unit.empty() && unit == f.unit ? static_cast<int>(i) : -1;
        put_field(out, *f.name != '\0' ? k + "." + f.name : k, f, items[i], channel);
      }
    }
  }
  return out;
}

bool same_bits(double a, double b) { return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b); }

// Compares the replayed samples with the recorded ones of the window [0, until_ns), matched
// by seq (the first recorded sample of a seq counts; later ones are re-deliveries).
template <class Topic>
StreamDiff compare(const std::string& unit, const std::vector<std::string>& channels, const Samples<Topic>& recorded,
                   const std::vector<typename Topic::Msg>& replayed, std::int64_t until_ns) {
  StreamDiff d;
  d.topic = Topic::name;
  d.unit = unit;
  d.channels = channels;
  d.max_abs.assign(channels.size(), 0.0);
  d.abs_diff.assign(channels.size(), {});
  std::map<std::uint32_t, std::size_t> rec_by_seq;
  for (std::size_t i = 0; i < recorded.msg.size(); ++i) {
    if (static_cast<std::int64_t>(recorded.msg[i].sim_time_ns()) >= until_ns) continue;
    ++d.recorded;
    rec_by_seq.emplace(recorded.msg[i].seq(), i);
  }
  static typename Topic::PubSub type;
  std::map<std::uint32_t, bool> seen;
  for (const auto& m_const : replayed) {
    if (static_cast<std::int64_t>(m_const.sim_time_ns()) >= until_ns) continue;
    ++d.replayed;
    auto m = m_const;  // serialize takes a non-const sample
    const auto it = rec_by_seq.find(m.seq());
    if (it == rec_by_seq.end()) {
      ++d.extra;
      continue;
    }
    seen[m.seq()] = true;
    ++d.compared;
    const auto& rec = recorded.msg[it->second];
    const bool same = logs::serialize_sample(type, m) == recorded.bytes[it->second];
    if (same) ++d.identical;
    const std::vector<Field> a = fields(rec, channels, unit), b = fields(m, channels, unit);
    std::vector<double> abs(channels.size(), 0.0);
    int first_field = -1;
    for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i) {
      if (!same_bits(a[i].value, b[i].value) && first_field < 0) first_field = static_cast<int>(i);
      const int c = a[i].channel;
      if (c >= 0 && c < static_cast<int>(channels.size()))
        abs[static_cast<std::size_t>(c)] = std::max(abs[static_cast<std::size_t>(c)], std::abs(a[i].value - b[i].value));
    }
    d.t_s.push_back(1e-9 * static_cast<double>(m.sim_time_ns()));
    const auto bin = static_cast<std::size_t>(std::max(0.0, std::floor(d.t_s.back() / d.bin_s)));
    if (d.bin_max.size() <= bin) d.bin_max.resize(bin + 1, std::vector<double>(channels.size(), 0.0));
    for (std::size_t c = 0; c < channels.size(); ++c) {
      d.abs_diff[c].push_back(abs[c]);
      d.max_abs[c] = std::max(d.max_abs[c], abs[c]);
      d.bin_max[bin][c] = std::max(d.bin_max[bin][c], abs[c]);
    }
    if (!same && (!d.has_first || m.seq() < d.first_seq)) {
      d.has_first = true;
      d.first_seq = m.seq();
      d.first_t_ns = static_cast<std::int64_t>(m.sim_time_ns());
      d.first_channel = -1;
      d.first_field = "serialized bytes";  // no field of the comparison differs: another one does
      d.first_recorded = d.first_replayed = 0.0;
      if (a.size() != b.size()) d.first_field = "number of fields";
      if (first_field >= 0) {
        const auto i = static_cast<std::size_t>(first_field);
        d.first_field = a[i].name;
        d.first_channel = a[i].channel;
        d.first_recorded = a[i].value;
        d.first_replayed = b[i].value;
      }
    }
  }
  d.missing = rec_by_seq.size() - seen.size();
  return d;
}

std::vector<std::string> rotor_channels(int n) {
  std::vector<std::string> c;
  for (int i = 0; i < n; ++i) c.push_back("rotor " + std::to_string(i + 1));
  return c;
}

const std::vector<std::string> kStateChannels = {"p_W_m", "v_W_mps", "q_WB", "omega_B_radps"};

template <class T>
void append(std::vector<T>& to, std::vector<T>&& from) {
  to.insert(to.end(), std::make_move_iterator(from.begin()), std::make_move_iterator(from.end()));
}

std::string seconds_text(double s) {
  std::ostringstream o;
  o << s << " s";
  return o.str();
}

// The run events of one node, for comparing that node's events.
Samples<node::topic::RunEvent> events_of(const Samples<node::topic::RunEvent>& all, const std::string& node) {
  Samples<node::topic::RunEvent> s;
  for (std::size_t i = 0; i < all.msg.size(); ++i) {
    if (std::string(all.msg[i].node()) != node) continue;
    s.msg.push_back(all.msg[i]);
    s.bytes.push_back(all.bytes[i]);
    s.recv_ns.push_back(all.recv_ns[i]);
  }
  return s;
}

// ---------------------------------------------------------------------------------------
// What of the recorded run cannot be reproduced: the compared window ends there.

// A controller restarted in the run (a drill's process_kill) starts afresh from whichever
// measurement it first hears: its commands after that are not a function of the log. Seen
// in the log as the controller's lifecycle going back to configuring/ready after running
// (a restarted recorder only re-delivers the last state), and in the drill's faults.
void find_controller_restart(const config::RunConfig& rc, const LogContents& log, NodeReplayResult& r, std::int64_t& until_ns) {
  for (const config::Fault& f : rc.faults) {
    if (f.kind != config::FaultKind::kProcessKill || f.node != "controller") continue;
    until_ns = std::min(until_ns, static_cast<std::int64_t>(std::llround(f.t_s * 1e9)));
    r.notes.push_back("the drill kills the controller at t = " + seconds_text(f.t_s) +
                      " (process_kill): the restarted controller starts afresh from whichever measurement it heard "
                      "first, which the log does not say; compared up to the kill");
  }
  bool running = false;
  for (std::size_t i = 0; i < log.node_states.msg.size(); ++i) {
    const msg::NodeState& s = log.node_states.msg[i];
    if (std::string(s.node()) != "controller") continue;
    if (s.state() == msg::NODE_RUNNING) running = true;
    if (!running || (s.state() != msg::NODE_CONFIGURING && s.state() != msg::NODE_READY)) continue;
    // The simulated time when the recorder heard the restart: the latest measurement recorded by then.
    std::int64_t t_ns = 0;
    for (std::size_t k = 0; k < log.measurements.msg.size(); ++k) {
      if (log.measurements.recv_ns[k] <= log.node_states.recv_ns[i])
        t_ns = std::max(t_ns, static_cast<std::int64_t>(log.measurements.msg[k].sim_time_ns()));
    }
    if (t_ns < until_ns) {
      until_ns = t_ns;
      r.notes.push_back("the controller restarted (its lifecycle went back to " +
                        std::string(s.state() == msg::NODE_READY ? "ready" : "configuring") +
                        " after running, recorded at about t = " + seconds_text(1e-9 * static_cast<double>(t_ns)) +
                        "): compared up to then");
    }
    break;
  }
}

// A sample the node got but the log lost (the recorder restarted, damage): the replayed node
// would miss it and diverge for a reason that is not the node's. Compared up to the first gap.
void find_input_gaps(const std::vector<msg::StateMeasurement>& meas, const LogContents& log, bool lockstep, NodeReplayResult& r,
                     std::int64_t& until_ns) {
  if (!meas.empty() && meas[0].seq() != 0) {
    until_ns = 0;
    r.notes.push_back("the log starts at state measurement " + std::to_string(meas[0].seq()) +
                      ", not 0 (the recorder started late): the controller's state at that tick is not in the log, "
                      "nothing compared");
    return;
  }
  for (std::size_t k = 1; k < meas.size(); ++k) {
    if (meas[k].seq() <= meas[k - 1].seq() + 1) continue;
    const auto t = static_cast<std::int64_t>(meas[k - 1].sim_time_ns());
    if (t < until_ns) {
      until_ns = t + 1;
      r.notes.push_back("the log misses state measurements " + std::to_string(meas[k - 1].seq() + 1) + " to " +
                        std::to_string(meas[k].seq() - 1) + " (after t = " + seconds_text(1e-9 * static_cast<double>(t)) +
                        "): compared up to the gap");
    }
    break;
  }
  if (!lockstep || log.telemetry.msg.empty()) return;
  // Lockstep: the controller waited for the telemetry of each tick as TelemetryRule says, and
  // where it raised telemetry_silent it went on without. A tick it waited for whose telemetry
  // the log lacks, without that event, is a gap in the log.
  std::vector<std::int64_t> tel_t;
  for (const auto& t : log.telemetry.msg) tel_t.push_back(static_cast<std::int64_t>(t.sim_time_ns()));
  std::sort(tel_t.begin(), tel_t.end());
  std::vector<std::int64_t> silent_t;
  for (const auto& e : log.events.msg)
    if (std::string(e.node()) == "controller" && std::string(e.kind()) == "telemetry_silent")
      silent_t.push_back(static_cast<std::int64_t>(e.sim_time_ns()));
  controller::TelemetryRule rule;
  for (const auto& m : meas) {
    const auto t = static_cast<std::int64_t>(m.sim_time_ns());
    if (t >= until_ns) break;
    // Whether the telemetry of t was heard is all the rule asks of the newest one.
    const bool heard = std::binary_search(tel_t.begin(), tel_t.end(), t);
    if (!rule.must_wait(m.sim_time_ns(), heard ? m.sim_time_ns() : 0)) continue;
    if (std::find(silent_t.begin(), silent_t.end(), t) != silent_t.end()) {
      rule.silent();
      continue;
    }
    until_ns = t;
    r.notes.push_back("the log has no ESC telemetry of t = " + seconds_text(1e-9 * static_cast<double>(t)) + " (tick " +
                      std::to_string(m.seq()) + "), which the controller answered with: compared up to then");
    break;
  }
}

template <class Msg>
void sort_by_sim_time(std::vector<Msg>& v) {
  std::stable_sort(v.begin(), v.end(), [](const Msg& a, const Msg& b) { return a.sim_time_ns() < b.sim_time_ns(); });
}

// ---------------------------------------------------------------------------------------
// The controller: measurements and ESC telemetry in; rotor commands, status, events out.

// What a replay of the controller can promise: nothing without measurements, and in real
// time not the live answers bit for bit.
bool controller_replayable(const config::RunConfig& rc, const LogContents& log, NodeReplayResult& r, std::string& error) {
  if (log.measurements.msg.empty()) {
    error = r.run_log + ": no hil/state_measurement samples: nothing to feed the controller";
    return false;
  }
  if (rc.time_mode != config::TimeMode::kLockstep) {
    r.reproducible = false;
    r.notes.push_back(
        "real time: the controller answered each measurement with whatever ESC telemetry had arrived by then, which the "
        "log does not record; the replay uses the telemetry of the measurement's time, so a difference is not a fault");
  }
  return true;
}

bool replay_controller(const config::RunConfig& rc, const LogContents& log, std::ostream& node_log, NodeReplayResult& r,
                       std::string& error) {
  if (!controller_replayable(rc, log, r, error)) return false;
  const bool lockstep = rc.time_mode == config::TimeMode::kLockstep;
  std::vector<msg::StateMeasurement> meas = log.measurements.msg;
  std::vector<msg::EscTelemetry> tel = log.telemetry.msg;
  sort_by_sim_time(meas);
  sort_by_sim_time(tel);
  std::int64_t until_ns = std::numeric_limits<std::int64_t>::max();
  find_controller_restart(rc, log, r, until_ns);
  find_input_gaps(meas, log, lockstep, r, until_ns);

  node::MemoryBus bus;
  node::Ports feeder(bus);
  auto& meas_out = feeder.output<node::topic::StateMeasurement>();
  auto& tel_out = feeder.output<node::topic::EscTelemetry>();
  auto& cmd_in = feeder.input<node::topic::RotorCommand>();
  auto& status_in = feeder.input<node::topic::ControllerStatus>();
  auto& events_in = feeder.input<node::topic::RunEvent>();
  node::Ports ports(bus);
  const config::LoadedRun run = config::load_run(rc);
  controller::ControllerNode ctl(run, ports, node_log);

  std::vector<msg::RotorCommand> commands;
  std::vector<msg::ControllerStatus> status;
  std::vector<msg::RunEvent> events;
  // The simulated clock follows the measurements' simulated time (the controller's timeouts
  // are measured on it); it moves on by at least 1 us a step.
  const Clock::time_point base = Clock::time_point{} + 1h;
  Clock::time_point now = base;
  ctl.activate(now);
  std::size_t next_tel = 0;
  std::uint64_t answers_due = 0;
  bool first = true;
  std::uint32_t last_seq = 0;
  for (const msg::StateMeasurement& m : meas) {
    if (static_cast<std::int64_t>(m.sim_time_ns()) >= until_ns) break;
    for (; next_tel < tel.size() && tel[next_tel].sim_time_ns() <= m.sim_time_ns(); ++next_tel) {
      tel_out.write(tel[next_tel]);
      ++r.inputs_fed;
    }
    meas_out.write(m);
    ++r.inputs_fed;
    if (first || m.seq() != last_seq) ++answers_due;  // a re-sent measurement is answered once
    first = false;
    last_seq = m.seq();
    now = std::max(now + 1us, base + std::chrono::nanoseconds(m.sim_time_ns()));
    node::Wake w = ctl.step(now);
    append(commands, cmd_in.take_all());
    // Waiting for the tick's telemetry (the log has none: the controller timed out live too).
    for (int guard = 0; commands.size() < answers_due && !ctl.failure() && guard < 1000; ++guard) {
      now += std::max<Clock::duration>(w.within, 1us);
      w = ctl.step(now);
      append(commands, cmd_in.take_all());
    }
    append(status, status_in.take_all());
    append(events, events_in.take_all());
    if (ctl.failure()) {
      node::report_failure(ctl, node_log);
      append(events, events_in.take_all());
      r.notes.push_back("the replayed controller stopped with exit status " + std::to_string(ctl.exit_code()) +
                        " at t = " + seconds_text(1e-9 * static_cast<double>(m.sim_time_ns())));
      break;
    }
  }
  r.compared_until_s = until_ns == std::numeric_limits<std::int64_t>::max() ? -1.0 : 1e-9 * static_cast<double>(until_ns);
  const int n = run.airframe.airframe.n_rotors();
  r.streams.push_back(compare<node::topic::RotorCommand>("rad/s", rotor_channels(n), log.commands, commands, until_ns));
  r.streams.push_back(compare<node::topic::ControllerStatus>("", {}, log.status, status, until_ns));
  r.streams.push_back(compare<node::topic::RunEvent>("", {}, events_of(log.events, "controller"), events, until_ns));
  return true;
}

// ---------------------------------------------------------------------------------------
// The plant (SIL, lockstep): rotor commands in; vehicle state, measurement, telemetry out.

bool replay_plant(const config::RunConfig& rc, const LogContents& log, std::ostream& node_log, NodeReplayResult& r,
                  std::string& error) {
  if (rc.wiring == config::Wiring::kHil) {
    error = r.run_log +
            ": a HIL plant cannot be replayed in-process: its rotor speeds come from the virtual ESCs' motor models over "
            "the motor wiring at every physics substep (plant/wiring), which the log does not record (replay the "
            "controller, or the whole run with --rerun)";
    return false;
  }
  if (rc.time_mode != config::TimeMode::kLockstep) {
    error = r.run_log +
            ": a real-time plant cannot be replayed: at each tick it takes the newest rotor command that had arrived by "
            "the wall clock, which the log does not record (a lockstep run replays)";
    return false;
  }
  std::map<std::uint32_t, msg::RotorCommand> command_of;  // the first recorded answer of each tick
  for (const auto& c : log.commands.msg) command_of.emplace(c.seq(), c);

  node::MemoryBus bus;
  node::Ports feeder(bus);
  auto& cmd_out = feeder.output<node::topic::RotorCommand>();
  auto& truth_in = feeder.input<node::topic::VehicleState>();
  auto& meas_in = feeder.input<node::topic::StateMeasurement>();
  auto& tel_in = feeder.input<node::topic::EscTelemetry>();
  auto& events_in = feeder.input<node::topic::RunEvent>();
  node::Ports ports(bus);
  node::Lifecycle lifecycle(ports, node::NodeName::kPlant);
  Clock::time_point now = Clock::time_point{} + 1h;
  const config::LoadedRun run = config::load_run(rc);
  plant::PlantNode plant(run, ports, lifecycle, node_log, [&now] { return now; });

  std::vector<msg::VehicleState> truth;
  std::vector<msg::StateMeasurement> meas;
  std::vector<msg::EscTelemetry> tel;
  std::vector<msg::RunEvent> events;
  std::int64_t until_ns = std::numeric_limits<std::int64_t>::max();
  std::size_t answered = 0;
  while (!plant.done() && !plant.failure()) {
    plant.step(now);
    now += 1us;
    append(truth, truth_in.take_all());
    append(meas, meas_in.take_all());
    append(tel, tel_in.take_all());
    if (answered == meas.size()) continue;  // a tick in progress: the plant has its answer
    const msg::StateMeasurement& m = meas[answered++];
    const auto it = command_of.find(m.seq());
    if (it == command_of.end()) {
      until_ns = static_cast<std::int64_t>(m.sim_time_ns()) + 1;
      r.notes.push_back("the log has no rotor command for tick " + std::to_string(m.seq()) + " (t = " +
                        seconds_text(1e-9 * static_cast<double>(m.sim_time_ns())) + "): replayed and compared up to then");
      break;
    }
    cmd_out.write(it->second);
    ++r.inputs_fed;
  }
  if (plant.failure()) node::report_failure(plant, node_log);
  if (plant.done() || plant.failure()) plant.end(now);
  append(truth, truth_in.take_all());
  append(tel, tel_in.take_all());
  append(events, events_in.take_all());
  if (plant.exit_code() != 0) r.notes.push_back("the replayed plant ended with exit status " + std::to_string(plant.exit_code()));
  r.compared_until_s = until_ns == std::numeric_limits<std::int64_t>::max() ? -1.0 : 1e-9 * static_cast<double>(until_ns);
  const int n = run.airframe.airframe.n_rotors();
  r.streams.push_back(compare<node::topic::VehicleState>("", kStateChannels, log.truth, truth, until_ns));
  r.streams.push_back(compare<node::topic::StateMeasurement>("", kStateChannels, log.measurements, meas, until_ns));
  r.streams.push_back(compare<node::topic::EscTelemetry>("rad/s", rotor_channels(n), log.telemetry, tel, until_ns));
  r.streams.push_back(compare<node::topic::RunEvent>("", {}, events_of(log.events, "plant"), events, until_ns));
  return true;
}

}  // namespace

bool NodeReplayResult::diverged() const {
  return std::any_of(streams.begin(), streams.end(), [](const StreamDiff& s) { return s.diverged(); });
}

bool replay_node_log(const std::string& node, const config::RunConfig& rc, const std::string& log_path, std::ostream& node_log,
                     NodeReplayResult& out, std::string& error) {
  const auto wall0 = std::chrono::steady_clock::now();
  out = NodeReplayResult{};
  out.node = node;
  out.run_log = log_path;
  out.wiring = rc.wiring;
  out.time_mode = rc.time_mode;
  out.faults = rc.faults;
  LogContents log;
  if (!read_log(log_path, log, error)) return false;
  if (log.malformed != 0)
    out.notes.push_back(std::to_string(log.malformed) + " recorded samples did not deserialize and were not replayed");
  if (log.stats.damaged_region_count != 0)
    out.notes.push_back("the log is damaged (" + std::to_string(log.stats.damaged_region_count) + " regions, about " +
                        std::to_string(log.stats.approx_records_lost) + " records lost)");
  bool ok = false;
  try {
    if (node == "controller") {
      ok = replay_controller(rc, log, node_log, out, error);
    } else if (node == "plant") {
      ok = replay_plant(rc, log, node_log, out, error);
    } else {
      error = "--node " + node + ": not a node that replays (controller, plant)";
    }
  } catch (const std::exception& e) {  // a configuration the node refuses (ConfigError names file and field)
    error = e.what();
    ok = false;
  }
  out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return ok;
}

}  // namespace hil::replay
