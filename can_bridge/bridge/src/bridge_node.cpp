#include "hil/can/bridge_node.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <ostream>

#include "hil/can/socketcan.hpp"
#include "hil/config/airframe_file.hpp"
#include "hil/dds/node_stats.hpp"

namespace hil::can {

namespace {
using namespace std::chrono_literals;
using node::Clock;

BridgeConfig bridge_config(const config::RunConfig& rc, const core::Airframe& airframe) {
  BridgeConfig cfg;
  cfg.node_id = static_cast<std::uint8_t>(rc.bridge_node_id);
  for (int i = 0; i < airframe.n_rotors(); ++i) {
    cfg.esc_node_ids.push_back(static_cast<std::uint8_t>(rc.esc_node_id_base + i));
    cfg.max_speed_radps.push_back(airframe.rotors[static_cast<size_t>(i)].max_speed_radps);
  }
  cfg.raw_command = rc.raw_command;
  cfg.unique_id = unique_id_of("org.hil.can_bridge/" + airframe.name + "/node" + std::to_string(cfg.node_id));
  cfg.software_major = HIL_VERSION_MAJOR;
  cfg.software_minor = HIL_VERSION_MINOR;
  return cfg;
}

Clock::duration seconds(double s) { return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s)); }
}  // namespace

BridgeNode::BridgeNode(const config::LoadedRun& run, node::Ports& ports, CanBus& bus, std::ostream& log)
    : rc_(run.config),
      log_(log),
      cfg_(bridge_config(rc_, run.airframe.airframe)),
      n_(static_cast<int>(cfg_.esc_node_ids.size())),
      lockstep_(rc_.time_mode == config::TimeMode::kLockstep),
      dt_us_(static_cast<std::uint64_t>(std::llround(1e6 / rc_.control_rate_hz))),
      status_period_us_(static_cast<std::uint64_t>(std::llround(1e6 / rc_.esc_status_rate_hz))),
      peer_timeout_(seconds(rc_.peer_timeout_s)),
      bridge_(cfg_),
      bus_(bus),
      readable_(bus),
      monitor_(cfg_.node_id, cfg_.esc_node_ids),
      faults_(rc_.seed, cfg_.esc_node_ids),
      commands_(ports.input<node::topic::RotorCommand>()),
      telemetry_(ports.output<node::topic::EscTelemetry>()),
      frames_out_(ports.output<node::topic::CanFrames>()),
      events_(ports, "can_bridge") {
  const auto n = static_cast<size_t>(n_);
  tel_.rotors().resize(n);
  w_.assign(n, 0.0);
  next_due_us_.assign(n, 0);
  wanted_.assign(n, 0);  // per tick; sized once (no allocation in the loop)
  late_count_.assign(n, 0);
  late_.assign(n, false);
  restart_sent_.assign(rc_.faults.size(), false);
  due_.assign(n, false);
  chunk_.reserve(FrameRecorder::kBatchFrames);
  bus_latency_us_.reserve(1 << 16);
}

std::uint64_t BridgeNode::wall_us(Clock::time_point now) const {
  return static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::microseconds>(now - t0_).count());
}

// Discovery: every ESC must answer GetNodeInfo before the run starts (the framework gives
// up after its match timeout, exit 3). The discovery's frames stay in the recorder until the
// run log's recorder has matched.
void BridgeNode::configure(Clock::time_point now) {
  t0_ = now;
  next_request_ = now;
  bridge_.set_mode(NodeStatus::kModeInitialization);
}

// Lockstep: simulation time has not started (uptime 0); real time: wall time.
std::uint32_t BridgeNode::discovery_uptime_s(Clock::time_point now) const {
  return lockstep_ ? 0 : static_cast<std::uint32_t>(wall_us(now) / 1'000'000);
}

// The rotors (1-based) whose ESC has not answered GetNodeInfo yet, e.g. "2, 5"; "" for none.
std::string BridgeNode::missing_escs() const {
  std::string missing;
  for (int i = 0; i < n_; ++i) {
    if (!bridge_.rotor(static_cast<size_t>(i)).node_info) missing += (missing.empty() ? "" : ", ") + std::to_string(i + 1);
  }
  return missing;
}

// Before DDS matched (up to a second in the sandbox) real-time ESCs already report; unread,
// their frames overflowed the socket's queue (counted as not recorded). Read as prepare
// reads them, so a lockstep run records the same frames in the same order.
void BridgeNode::listen(Clock::time_point) { pump(0); }

void BridgeNode::prepare(Clock::time_point now) {
  if (bridge_.node_status_due(wall_us(now))) last_node_status_ = now;
  send_node_status(wall_us(now), discovery_uptime_s(now));
  if (missing_escs().empty()) return;
  // A request to each ESC that has not answered yet, every 200 ms (the echo of every frame
  // sent wakes the receive, so the pace is the clock's).
  if (now >= next_request_) {
    next_request_ = now + 200ms;
    for (int i = 0; i < n_; ++i) {
      if (bridge_.rotor(static_cast<size_t>(i)).node_info) continue;
      TxFrames req;
      bridge_.request_node_info(static_cast<size_t>(i), req);
      send_all(req);
    }
  }
  pump(0);
}

bool BridgeNode::ready(std::string& waiting_for) const {
  const std::string missing = missing_escs();
  if (!missing.empty()) waiting_for = "the ESCs of rotors " + missing + " did not answer GetNodeInfo on " + rc_.can_iface;
  return missing.empty();
}

void BridgeNode::activate(Clock::time_point now) {
  discovered_ = true;
  bridge_.set_mode(NodeStatus::kModeOperational);
  // The new mode at once, but never two NodeStatus within 2 ms (DSDL MIN_BROADCASTING_PERIOD_MS).
  if (now - last_node_status_ >= std::chrono::milliseconds(NodeStatus::kMinBroadcastingPeriodMs)) {
    TxFrames ns;
    bridge_.node_status(wall_us(now), discovery_uptime_s(now), ns);
    send_all(ns);
  }
  if (lockstep_) bridge_.restart_node_status();  // from here on simulation time
  log_ << "can bridge: " << n_ << " ESCs found on " << rc_.can_iface << std::endl;
}

// Sent frames are recorded when their echo comes back (pump), in bus order.
void BridgeNode::send_all(const TxFrames& frames) {
  for (const Frame& f : frames.view()) bus_.send(f);
}

// NodeStatus of the bridge itself, at 1 Hz on the run's clock, and its answers to other
// nodes' GetNodeInfo requests.
void BridgeNode::send_node_status(std::uint64_t clock_us, std::uint32_t uptime_s) {
  TxFrames out;
  while (bridge_.node_info_requested()) {
    bridge_.answer_node_info(uptime_s, out);
    send_all(out);
  }
  if (!bridge_.node_status_due(clock_us)) return;
  bridge_.node_status(clock_us, uptime_s, out);
  send_all(out);
}

// Every frame the bus brought, up to max_frames: into the recorder and the load meters; its
// own frames to the time sync; the others through the fault link into the bridge's logic at
// stamp_us. Bounded: where frames come faster than the bridge reads them (the sandbox's one
// CPU shared by ten processes), an unbounded read never returned to the step.
std::size_t BridgeNode::pump(std::uint64_t stamp_us, std::size_t max_frames) {
  Frame f;
  std::size_t n = 0;
  for (; n < max_frames && bus_.receive(f, 0); ++n) {
    recorder_.record(f);
    if (!f.extended) {  // not DroneCAN
      monitor_.on_standard_frame(f.len);
      continue;
    }
    monitor_.on_frame(f, f.own);
    if (f.own) {
      bridge_.on_own_frame(f, f.timestamp_us);
      continue;
    }
    if (faults_.receive(f)) bridge_.on_frame(f, stamp_us);
  }
  publish_full_batches(stamp_us);
  return n;
}

// Drill CAN faults (docs/drills.md) in force at t_s. They act on command and ESC traffic;
// the lockstep GlobalTimeSync is the simulation's clock, not payload, and is exempt.
void BridgeNode::update_can_faults(double t_s) {
  CanFaultRates c;
  for (const config::Fault& f : rc_.faults) {
    if (!f.is_bridge() || !f.active_at(t_s)) continue;
    if (f.kind == config::FaultKind::kCanLoss) c.loss = f.value;
    if (f.kind == config::FaultKind::kCanCorrupt) c.corruption = f.value;
    if (f.kind == config::FaultKind::kCanLatency) c.latency_s = f.value;
  }
  if (c != faults_.rates()) {
    events_.warn(static_cast<std::uint64_t>(t_s * 1e9), "can_fault",
                 "CAN faults: loss " + std::to_string(c.loss) + ", corruption " + std::to_string(c.corruption) + ", latency " +
                     std::to_string(c.latency_s) + " s");
  }
  faults_.set_rates(c);
}

// A drill's esc_restart: RestartNode to each of its ESCs, once, in the first tick at or
// after its time (before that tick's time sync: in lockstep the ESC restarts at the tick's
// start, whatever the scheduling).
void BridgeNode::carry_out_esc_restarts(std::uint64_t t_us) {
  for (std::size_t k = 0; k < rc_.faults.size(); ++k) {
    const config::Fault& f = rc_.faults[k];
    if (f.kind != config::FaultKind::kEscRestart || restart_sent_[k] || 1e6 * f.t_s > static_cast<double>(t_us)) continue;
    restart_sent_[k] = true;
    for (const int rotor : f.rotors) {
      TxFrames req;
      bridge_.request_restart(static_cast<std::size_t>(rotor), req);
      send_all(req);
      events_.warn(t_us * 1000, "fault",
                   "esc_restart rotor " + std::to_string(rotor + 1) + ": RestartNode sent to node " +
                       std::to_string(cfg_.esc_node_ids[static_cast<std::size_t>(rotor)]));
    }
  }
}

// Real time: NodeStatus on wall time, and GlobalTimeSync as the DSDL defines it.
void BridgeNode::real_time_housekeeping(Clock::time_point now) {
  send_node_status(wall_us(now), static_cast<std::uint32_t>(wall_us(now) / 1'000'000));
  if (bridge_.real_time_sync_due(wall_us(now))) {
    TxFrames sync;
    bridge_.real_time_sync(wall_us(now), sync);
    send_all(sync);
  }
}

node::Wake BridgeNode::step(Clock::time_point now) {
  if (!lockstep_) return real_time_step(now);
  // Lockstep: one tick per command, each closed once every Status due by its end is in.
  while (true) {
    if (tick_.open) {
      if (!status_wait_over(now)) return {&readable_, std::min<Clock::duration>(20ms, tick_.deadline - now)};
      close_tick(now);
    }
    if (!commands_.take(cmd_)) break;
    // A repeated answer to the same tick is ignored.
    if (commanded_ && cmd_.seq() == last_seq_) continue;
    start_tick(cmd_, now);
  }
  check_commands_alive(now);
  return {&commands_, 50ms};
}

// Real time: the newest command goes on the bus; the ones it superseded while the bridge
// was not scheduled are stale and are counted, not sent (taking them one by one, a bridge
// slower than the controller never left the loop, and never sent its NodeStatus or time sync).
node::Wake BridgeNode::real_time_step(Clock::time_point now) {
  real_time_housekeeping(now);
  bool any = false;
  while (commands_.take(cmd_)) {
    if (any) ++superseded_commands_;
    any = true;
  }
  if (any) start_tick(cmd_, now);
  const bool behind = pump(wall_us(now)) == kFramesPerPump;
  check_commands_alive(now);
  // Behind the bus: read on at once (the time sync learns its transmission time from the
  // echo, which waits behind every frame queued before it).
  return {&commands_, behind ? 0ms : 1ms};
}

void BridgeNode::check_commands_alive(Clock::time_point now) {
  if (commanded_ && now - last_command_ > peer_timeout_) fail("peer_silent", "no rotor command for " + std::to_string(rc_.peer_timeout_s) + " s");
}

void BridgeNode::start_tick(const msg::RotorCommand& cmd, Clock::time_point now) {
  last_seq_ = cmd.seq();
  if (!commanded_ && lockstep_) monitor_.reset_vehicle();  // the vehicle's traffic per simulated second
  commanded_ = true;
  recording_ = true;  // the plant starts only once the recorder matched
  last_command_ = now;
  for (int i = 0; i < n_ && i < static_cast<int>(cmd.omega_cmd_radps().size()); ++i) {
    w_[static_cast<size_t>(i)] = cmd.omega_cmd_radps()[static_cast<size_t>(i)];
  }
  const std::uint64_t cmd_time_us = cmd.sim_time_ns() / 1000;  // the plant's clock
  const std::uint64_t t_now_us = lockstep_ ? cmd_time_us : wall_us(now);
  if (!rc_.faults.empty()) update_can_faults(1e-6 * static_cast<double>(t_now_us));
  TxFrames frames;
  bridge_.command(w_, frames);
  faults_.send(frames.view(), t_now_us, bus_);
  if (!rc_.faults.empty()) carry_out_esc_restarts(t_now_us);
  faults_.release_due(t_now_us, bus_);
  if (!lockstep_) {
    pump(wall_us(now));
    bridge_.update(wall_us(now));
    publish_telemetry(cmd.seq(), wall_us(now), cmd_time_us);
    return;
  }
  // Lockstep: carry the end of the tick to the ESCs, then wait for every Status due by then.
  tick_ = {true, cmd.seq(), cmd_time_us + dt_us_, now, now + peer_timeout_ / 2, false};
  bridge_.time_sync(tick_.end_us, frames);
  send_all(frames);
  send_node_status(t_now_us, static_cast<std::uint32_t>(t_now_us / 1'000'000));
  open_status_wait(now);
}

// Which ESCs' Status the tick waits for: a Status that is due, unless the ESC already went
// silent (offline) or missed its last one (late: waited for again once it reports). The
// faults' destroyed Status count as heard. Half the peer timeout: a late ESC is reported
// (late_status) before the plant gives up.
void BridgeNode::open_status_wait(Clock::time_point) {
  for (int i = 0; i < n_; ++i) {
    const auto k = static_cast<size_t>(i);
    const RotorLink& l = bridge_.rotor(k);
    // A late ESC that reports again (e.g. restarted) is due on the Status grid from there.
    if (late_[k] && l.status_count > late_count_[k]) {
      late_[k] = false;
      next_due_us_[k] = next_on_grid(tick_.end_us);
    }
    const bool lost = (l.seen && !l.online) || late_[k];
    const std::uint64_t heard = l.status_count + faults_.status_lost(k);
    due_[k] = tick_.end_us >= next_due_us_[k] && !lost;
    wanted_[k] = due_[k] ? heard + 1 : heard;
    tick_.any_due = tick_.any_due || due_[k];
  }
}

bool BridgeNode::status_wait_over(Clock::time_point now) {
  auto all_in = [&] {
    for (int i = 0; i < n_; ++i) {
      const auto k = static_cast<size_t>(i);
      if (bridge_.rotor(k).status_count + faults_.status_lost(k) < wanted_[k]) return false;
    }
    return true;
  };
  if (all_in() || now > tick_.deadline) return true;
  pump(tick_.end_us);
  return all_in();
}

void BridgeNode::close_tick(Clock::time_point now) {
  tick_.open = false;
  if (tick_.any_due) bus_latency_us_.push_back(std::chrono::duration<double, std::micro>(now - tick_.sent).count());
  for (int i = 0; i < n_; ++i) {
    const auto k = static_cast<size_t>(i);
    if (!due_[k]) continue;
    const RotorLink& l = bridge_.rotor(k);
    if (l.status_count + faults_.status_lost(k) >= wanted_[k]) {
      next_due_us_[k] = next_on_grid(tick_.end_us);
    } else {
      ++late_status_;
      late_[k] = true;
      late_count_[k] = l.status_count;
      log_ << "can bridge: ESC of rotor " << i + 1 << " missed its Status at t = " << 1e-6 * static_cast<double>(tick_.end_us)
           << " s; not waiting for it until it reports again" << std::endl;
    }
  }
  pump(tick_.end_us);  // StatusExtended / NodeStatus that came along
  bridge_.update(tick_.end_us);
  sim_end_us_ = tick_.end_us;
  publish_telemetry(tick_.seq, tick_.end_us, tick_.end_us);
}

// The telemetry as of t_us on the bridge's clock, stamped with stamp_us on the plant's (one
// source clock for every node: lockstep, both are simulation time; real time, the stamp is
// the plant time of the command just answered).
void BridgeNode::publish_telemetry(std::uint32_t seq, std::uint64_t t_us, std::uint64_t stamp_us) {
  tel_.sim_time_ns(stamp_us * 1000);
  tel_.seq(seq);
  for (int i = 0; i < n_; ++i) {
    const RotorLink& l = bridge_.rotor(static_cast<size_t>(i));
    auto& r = tel_.rotors()[static_cast<size_t>(i)];
    r.node_id(cfg_.esc_node_ids[static_cast<size_t>(i)]);
    r.omega_radps(l.omega_radps);
    r.failure_flags(l.failure_flags);
    r.health(static_cast<msg::Health>(std::min<int>(l.health, 3)));
    r.error_count(l.error_count);
    const std::uint64_t age = l.seen && t_us >= l.last_status_us ? t_us - l.last_status_us : 0xFFFFFFFFu;
    r.status_age_us(static_cast<std::uint32_t>(std::min<std::uint64_t>(age, 0xFFFFFFFFu)));
    r.online(l.online);
    r.voltage_V(l.voltage_v);
    r.current_A(l.current_a);
    r.temperature_K(l.temperature_k);
    r.power_rating_pct(l.power_rating_pct);
  }
  telemetry_.write(tel_);
  // The tick's frames: the full batches, then the rest (possibly none) as its last batch.
  publish_full_batches(stamp_us);
  recorder_.pop_current(chunk_);
  publish_frames(chunk_, stamp_us);
}

// The bus into the run log (docs/dronecan.md "Recording"): batches wait in the recorder
// until the recorder has matched (the first command; DDS would drop them before), then go
// out as soon as they are full and at the end of every tick.
void BridgeNode::publish_frames(const std::vector<Frame>& frames, std::uint64_t t_us) {
  batch_.frames().resize(frames.size());
  for (std::size_t k = 0; k < frames.size(); ++k) {
    msg::CanFrame& c = batch_.frames()[k];
    c.timestamp_us(frames[k].timestamp_us);
    c.id(frames[k].id);
    c.len(frames[k].len);
    std::array<uint8_t, 8> d{};
    std::memcpy(d.data(), frames[k].data, 8);
    c.data(d);
    c.tx(frames[k].own);  // the bridge's own frames, seen as their echo
    c.extended(frames[k].extended);
  }
  batch_.sim_time_ns(t_us * 1000);
  batch_.seq(batch_seq_++);
  batch_.frames_not_recorded(frames_not_recorded());
  if (!frames_out_.write(batch_)) frames_write_failed_ += frames.size();
}

void BridgeNode::publish_full_batches(std::uint64_t t_us) {
  while (recording_ && recorder_.pop_full(chunk_)) publish_frames(chunk_, t_us);
}

std::uint64_t BridgeNode::frames_not_recorded() const {
  return frames_write_failed_ + recorder_.frames_dropped() + bus_.counters().rx_dropped;
}

// The last frames (echoes of the last tick) and the final count of what the log lacks.
void BridgeNode::end(Clock::time_point now) {
  pump(sim_end_us_, kFramesAtEnd);
  if (recording_) {
    publish_full_batches(sim_end_us_);
    recorder_.pop_current(chunk_);
    publish_frames(chunk_, sim_end_us_);
  }
  not_recorded_ = frames_not_recorded() + (recording_ ? 0 : recorder_.frames_recorded());
  if (not_recorded_ > 0) {
    events_.warn(sim_end_us_ * 1000, "can_frames_not_recorded",
                 std::to_string(not_recorded_) + " CAN frames are missing from the run log (failed DDS writes " +
                     std::to_string(frames_write_failed_) + ", socket overruns " + std::to_string(bus_.counters().rx_dropped) +
                     ", recorder queue full " + std::to_string(recorder_.frames_dropped()) + ")");
  }
  wall_s_ = 1e-6 * static_cast<double>(wall_us(now));
  nlohmann::json j;
  stats(j);
  log_ << "can bridge: vehicle bus load " << 100 * j["vehicle_bus_load_per_sim_s"].get<double>()
       << " % per simulated second, bus " << 100 * j["bus_load_per_wall_s"].get<double>() << " % per wall second, "
       << not_recorded_ << " frames not recorded, exit " << exit_code() << std::endl;
  for (const auto& o : j["other_nodes"]) {
    log_ << "can bridge: another node on the bus: node " << o["node_id"] << ", " << o["frames"] << " frames ("
         << o["command_frames"] << " ESC commands, " << o["request_frames"] << " service requests), "
         << o["esc_answer_frames"] << " frames of ESC answers to it" << std::endl;
  }
}

// Bus load (docs/dronecan.md "Bus load"), as a fraction of a 1 Mbit/s classic CAN bus:
// every frame on the bus per wall second the bridge watched it, and the vehicle's own
// traffic per simulated second (lockstep: from the first tick; real time: wall time).
void BridgeNode::stats(nlohmann::json& j) const {
  const double wall_s = wall_s_;
  const double sim_s = lockstep_ ? 1e-6 * static_cast<double>(sim_end_us_) : wall_s;
  auto per = [](double count, double s) { return s > 0 ? count / s : 0.0; };
  const BridgeStats& s = bridge_.stats();
  j["iface"] = rc_.can_iface;
  j["sim_s"] = sim_s;
  j["wall_s"] = wall_s;
  j["vehicle_bus_load_per_sim_s"] = sim_s > 0 ? monitor_.vehicle().load_fraction(sim_s) : 0.0;
  j["vehicle_frames"] = monitor_.vehicle().frames();
  j["vehicle_frames_per_sim_s"] = per(static_cast<double>(monitor_.vehicle().frames()), sim_s);
  j["bus_load_per_wall_s"] = wall_s > 0 ? monitor_.bus().load_fraction(wall_s) : 0.0;
  j["bus_frames"] = monitor_.bus().frames();
  j["bus_frames_per_wall_s"] = per(static_cast<double>(monitor_.bus().frames()), wall_s);
  j["bus_foreign_frames"] = monitor_.foreign_frames();
  j["tx_frames"] = s.tx_frames;
  j["rx_frames"] = s.rx_frames;
  j["command_frames_per_s"] = per(static_cast<double>(s.tx_command_frames), sim_s);
  j["status_per_s"] = per(static_cast<double>(s.rx_status), sim_s);
  j["node_status_frames"] = s.tx_node_status;
  j["foreign_frames"] = s.foreign_frames;
  j["other_nodes"] = other_nodes_json();
  nlohmann::json restarts = nlohmann::json::array();
  for (int i = 0; i < n_; ++i) restarts.push_back(bridge_.rotor(static_cast<size_t>(i)).restarts_confirmed);
  j["esc_restarts_confirmed"] = restarts;  // per rotor: RestartNode answered ok (esc_restart faults)
  j["node_info_answered"] = s.node_info_answered;
  j["node_info_not_answered"] = s.node_info_not_answered;
  j["rx_errors"] = bridge_.rx_counters().errors();
  j["rx_ignored"] = bridge_.rx_counters().ignored();
  j["rx_bad_crc"] = bridge_.rx_counters().bad_crc;
  j["socket_rx_dropped"] = bus_.counters().rx_dropped;
  j["socket_tx_failed"] = bus_.counters().tx_errors + bus_.counters().would_block;
  j["frames_recorded"] = recorder_.frames_recorded();
  j["frames_not_recorded"] = not_recorded_;
  j["frame_stamps_raised"] = recorder_.stamps_raised();
  j["late_status"] = late_status_;
  j["superseded_commands"] = superseded_commands_;
  j["injected_lost_frames"] = faults_.counters().lost_frames;
  j["injected_corrupted_frames"] = faults_.counters().corrupted_frames;
  j["injected_delayed_frames"] = faults_.counters().delayed_frames;
  j["command_to_telemetry_us_p50"] = dds::percentile(bus_latency_us_, 0.5);
  j["command_to_telemetry_us_p99"] = dds::percentile(bus_latency_us_, 0.99);
}

// The other nodes on the bus (a second master, a tool), each named by its node id.
nlohmann::json BridgeNode::other_nodes_json() const {
  nlohmann::json a = nlohmann::json::array();
  const auto& others = monitor_.other_nodes();
  for (std::size_t id = 0; id < others.size(); ++id) {
    const OtherNode& o = others[id];
    if (o.frames == 0 && o.answer_frames == 0) continue;
    a.push_back({{"node_id", id},
                 {"frames", o.frames},
                 {"command_frames", o.command_frames},
                 {"request_frames", o.request_frames},
                 {"esc_answer_frames", o.answer_frames}});
  }
  return a;
}

int run_bridge_node(const node::ProcessContext& context) {
  const config::RunConfig& rc = context.run.config;
  // Its own frames come back (in bus order, with the kernel's stamp): the log records every
  // frame once, as the bus carried it, and the real-time time sync learns when it went out.
  SocketCanOptions bus_options;
  bus_options.receive_own_messages = true;
  // The kernel's receive buffer (a few hundred frames): in real time a deeper one only
  // delays what the bridge reads (in the sandbox, by seconds: the time sync's echoes came
  // too late to carry). What overflows is counted (socket_rx_dropped). The socket opens
  // once the DDS participant exists (up to a second in the sandbox, while real-time ESCs
  // report and nobody would read), and is read from configure on (BridgeNode::listen).
  node::DdsProcess process(context, node::NodeName::kCanBridge);
  SocketCan bus(rc.can_iface, bus_options);
  BridgeNode bridge(context.run, process.ports, bus, context.log);
  return process.run(bridge);
}

}  // namespace hil::can
