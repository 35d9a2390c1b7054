#include "hil/virtual_esc/esc_node.hpp"

#include <poll.h>

#include <algorithm>
#include <array>
#include <fstream>
#include <memory>
#include <optional>
#include <chrono>
#include <ostream>

#include "hil/can/socketcan.hpp"
#include "hil/config/airframe_file.hpp"
#include "hil/core/analysis.hpp"

namespace hil::can {

namespace {
using namespace std::chrono_literals;
using node::Clock;

std::uint64_t micros(Clock::duration d) {
  return static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::microseconds>(d).count());
}
}  // namespace


VirtualEsc EscNode::make_esc(const config::LoadedRun& run, int rotor_index, bool restarted) {
  const config::RunConfig& rc = run.config;
  const config::AirframeFile& af = run.airframe;
  const core::Rotor& rotor = af.airframe.rotors[static_cast<size_t>(rotor_index)];
  VirtualEscConfig cfg;
  cfg.node_id = static_cast<std::uint8_t>(rc.esc_node_id_base + rotor_index);
  cfg.esc_index = static_cast<std::uint8_t>(rotor_index);
  cfg.status_rate_hz = rc.esc_status_rate_hz;
  cfg.physics_rate_hz = rc.physics_rate_hz;
  cfg.lockstep = rc.time_mode == config::TimeMode::kLockstep;  // real time: a GlobalTimeSync is no clock
  for (const int n : rc.esc_command_sources) cfg.command_sources.set(static_cast<std::size_t>(n));
  cfg.unique_id = unique_id_of("org.hil.virtual_esc/" + af.airframe.name + "/rotor" + std::to_string(rotor_index) + "/node" +
                               std::to_string(cfg.node_id));
  cfg.software_major = HIL_VERSION_MAJOR;
  cfg.software_minor = HIL_VERSION_MINOR;
  VirtualEsc esc(rotor, core::seed000_motor_config(rotor, rc.motor_quantization_bits, rc.motor_noise), cfg,
                 core::motor_noise_seed(rc.seed, rotor_index));
  if (restarted) esc.join_at_first_sync();
  // Lockstep starts as a simulation does, at hover speed; in real time nothing moves before
  // a first command, as on a real ESC.
  if (rc.start_at_hover_speed && cfg.lockstep && !restarted) {
    const core::AirframeAnalysis& a = run.analysis;
    if (a.hover_input.defined) {
      esc.motor().reset(core::expand_to_all(a.hover_input.speed_radps, a.active, af.airframe.n_rotors())[rotor_index]);
    }
  }
  return esc;
}

// Lockstep without a GlobalTimeSync for 3/4 of the peer timeout (longer than the bridge
// ever waits for a late ESC, shorter than the plant waits for the bridge): the bridge is
// gone, and the ESC runs on its own clock from the last synchronised time.
EscNode::EscNode(const config::LoadedRun& run, int rotor_index, bool restarted, CanBus& bus, plant::MotorWiringClient* wiring,
                 std::ostream& log)
    : rc_(run.config),
      rotor_(rotor_index),
      lockstep_(rc_.time_mode == config::TimeMode::kLockstep),
      me_("virtual ESC of rotor " + std::to_string(rotor_index + 1)),
      log_(log),
      esc_(make_esc(run, rotor_index, restarted)),
      bus_(bus),
      readable_(bus),
      wiring_(wiring),
      filtered_node_id_(esc_.node_id()),
      sync_lost_after_(std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(0.75 * rc_.peer_timeout_s))) {
  schedule_faults();
  log_ << me_ << ": node " << int(rc_.esc_node_id_base + rotor_index) << " on " << rc_.can_iface << ", "
       << (lockstep_ ? "lockstep" : "real time") << std::endl;
}

// Drill faults of this rotor, carried out by the ESC when the motor's time reaches them.
void EscNode::schedule_faults() {
  for (const config::Fault& f : rc_.faults) {
    if (!f.is_rotor() || std::find(f.rotors.begin(), f.rotors.end(), rotor_) == f.rotors.end()) continue;
    scheduled_names_.push_back(config::to_string(f.kind));
    if (!esc_.schedule({static_cast<std::uint64_t>(std::llround(f.t_s * 1e6)), *f.motor_fault()})) {
      config_error_ =
          me_ + ": more rotor faults than an ESC holds (16), or out of time order: " + std::string(config::to_string(f.kind)) +
          " at " + std::to_string(f.t_s) + " s not scheduled";
      return;
    }
  }
}

std::uint64_t EscNode::now_us(Clock::time_point now) const { return micros(now - t0_); }

node::Wake EscNode::step(Clock::time_point now) {
  if (!started_) {
    started_ = true;
    t0_ = last_sync_wall_ = own_clock_since_ = now;
  }
  Frame frame;
  const bool got = bus_.receive(frame, 0);
  if (got && frame.extended) esc_.on_frame(frame, lockstep_ && !own_clock_ ? esc_.time_us() : now_us(now));
  follow_time_sync(now);
  if (!lockstep_) esc_.advance_to(now_us(now));
  if (own_clock_) esc_.advance_to(own_clock_from_us_ + micros(now - own_clock_since_));
  log_changes();
  for (const Frame& f : esc_.outgoing()) tx_failed_ += bus_.send(f) ? 0 : 1;
  esc_.clear_outgoing();
  if (esc_.node_id() != filtered_node_id_) {  // param node_id changed: its requests now
    filtered_node_id_ = esc_.node_id();
    const std::vector<Filter> filters = esc_filters(filtered_node_id_);
    if (!bus_.set_filters(filters)) log_ << me_ << ": cannot set the CAN filters for node " << int(filtered_node_id_) << std::endl;
  }
  wire(now);
  // One frame a step (each GlobalTimeSync its own motor wiring sample); at once while
  // frames are queued.
  if (got) return {nullptr, Clock::duration::zero()};
  if (lockstep_) return {&readable_, 100ms};
  // Real time: a command frame wakes the ESC; otherwise its next Status is due. (Waking
  // every millisecond, six idle ESCs alone filled the sandbox's one CPU, and a real-time HIL
  // start missed its 30 s readiness timeout.)
  const std::uint64_t t_us = now_us(now), due_us = esc_.next_status_us();
  return {&readable_, std::chrono::microseconds(std::clamp<std::uint64_t>(due_us > t_us ? due_us - t_us : 0, 1000, 10000))};
}

// Lockstep: the clock is the bridge's GlobalTimeSync, or the ESC's own once it stopped.
void EscNode::follow_time_sync(Clock::time_point now) {
  if (!lockstep_) return;
  if (esc_.last_sync_us() != last_sync_us_) {
    last_sync_us_ = esc_.last_sync_us();
    last_sync_wall_ = now;
    if (own_clock_) log_ << me_ << ": time sync is back" << std::endl;
    own_clock_ = false;
  } else if (!own_clock_ && last_sync_us_ > 0 && now - last_sync_wall_ > sync_lost_after_) {
    own_clock_ = true;
    own_clock_since_ = now;
    own_clock_from_us_ = esc_.time_us();
    log_ << me_ << ": no time sync for " << 0.75 * rc_.peer_timeout_s
         << " s at t = " << 1e-6 * static_cast<double>(own_clock_from_us_) << " s: running on its own clock" << std::endl;
  }
}

// The node log: the drill's faults as the motor met them, the command timeout.
void EscNode::log_changes() {
  for (; faults_logged_ < esc_.faults_applied(); ++faults_logged_) {
    log_ << me_ << ": " << scheduled_names_[faults_logged_]
         << " at t = " << 1e-6 * static_cast<double>(esc_.fault(faults_logged_).t_us) << " s" << std::endl;
  }
  const bool now_timed_out = (esc_.status_flags() & esc_flags::kCommandTimeout) != 0;
  if (now_timed_out && !timed_out_) {
    ++command_timeouts_;
    log_ << me_ << ": no command for 200 ms at t = " << 1e-6 * static_cast<double>(esc_.time_us()) << " s: output zeroed"
         << std::endl;
  }
  timed_out_ = now_timed_out;
  if (esc_.service_events() != events_logged_) {  // one a step at most: a step takes one frame
    events_logged_ = esc_.service_events();
    log_service_event(esc_.last_service_event());
  }
}

void EscNode::log_service_event(const VirtualEsc::ServiceEvent& e) {
  using K = VirtualEsc::ServiceEvent::Kind;
  log_ << me_ << ": at t = " << 1e-6 * static_cast<double>(e.t_us) << " s node " << int(e.source_node_id) << " ";
  switch (e.kind) {
    case K::kParamSet: log_ << "set " << kEscParams[e.param].name << " = " << e.value; break;
    case K::kParamRejected:
      log_ << "asked for " << kEscParams[e.param].name << " = " << e.value << ": refused (range " << kEscParams[e.param].min
           << " to " << kEscParams[e.param].max << (kEscParams[e.param].integer ? ", an integer" : "") << ")";
      break;
    case K::kSave: log_ << "saved the parameters"; break;
    case K::kErase: log_ << "erased the saved parameters (the defaults at the next restart)"; break;
    case K::kRestart: log_ << "restarted the ESC (RestartNode): motor stopped, saved parameters loaded"; break;
    case K::kRestartRejected: log_ << "sent RestartNode with a wrong magic number: refused"; break;
  }
  log_ << std::endl;
}

// The motor's wires to the plant (plant/wiring): each time the motor's clock moved
// (lockstep: once per GlobalTimeSync), the propeller's speed at every substep.
void EscNode::wire(Clock::time_point now) {
  if (wiring_ == nullptr) {
    esc_.clear_motor_substeps();
    return;
  }
  if (!wiring_->connected() && now - last_connect_try_ > 100ms) {
    last_connect_try_ = now;
    if (wiring_->connect()) log_ << me_ << ": motor wired to the plant" << std::endl;
  }
  if (wiring_->connected() && (esc_.time_us() != wiring_t_us_ || !wiring_sent_once_)) {
    plant::MotorWiringSample sample;
    const std::span<const double> sub = esc_.motor_substeps();
    sample.count = static_cast<std::uint8_t>(std::min<std::size_t>(sub.size(), plant::MotorWiringSample::kMaxSubsteps));
    std::copy(sub.end() - sample.count, sub.end(), sample.effective_speed_radps.begin());
    sample.rotor = static_cast<std::uint8_t>(rotor_);
    sample.t_end_us = esc_.time_us();
    sample.motor_flags = core::motor_failure_flags(esc_.motor().state());
    if (wiring_->send(sample)) {
      wiring_t_us_ = esc_.time_us();
      wiring_sent_once_ = true;
    }
  }
  esc_.clear_motor_substeps();
}

void EscNode::stats(nlohmann::json& j) const {
  j["rotor"] = rotor_ + 1;
  j["node_id"] = rc_.esc_node_id_base + rotor_;
  j["sim_time_s"] = 1e-6 * static_cast<double>(esc_.time_us());
  j["error_count"] = esc_.error_count();  // what esc.Status.error_count reports
  j["rx_errors"] = esc_.rx_counters().errors();
  j["rx_ignored"] = esc_.rx_counters().ignored();  // for other nodes, other types: not errors
  j["rx_bad_crc"] = esc_.rx_counters().bad_crc;
  j["invalid_commands"] = esc_.invalid_commands();
  j["tx_failed"] = tx_failed_;
  j["command_timeouts"] = command_timeouts_;
  j["status_sent"] = esc_.status_sent();
  j["status_skipped"] = esc_.status_skipped();  // real time: the ESC not run for a whole Status period
  j["commands_rejected"] = esc_.commands_rejected();  // from nodes not in esc_command_sources
  if (esc_.commands_rejected() > 0) j["last_rejected_source"] = esc_.last_rejected_source();
  j["commands_while_initializing"] = esc_.commands_while_initializing();
  j["restarts"] = esc_.restarts();
  j["service_requests"] = esc_.service_events();  // parameter sets, opcodes, restarts
  for (std::size_t i = 0; i < kEscParams.size(); ++i) j["params"][std::string(kEscParams[i].name)] = esc_.params()[i];
  j["motor_mode"] = core::to_string(esc_.motor().state().mode);
  j["wiring_send_failures"] = wiring_ != nullptr ? wiring_->send_failures() : 0;
  j["wiring_substeps_lost"] = esc_.motor_substeps_lost();
}

// The frames that concern an ESC with node id `node_id`, kept by the kernel: commands and the
// time sync from any node, and service requests addressed to it. Filtering spares a wake-up for
// every Status the other ESCs send (in the vcan sandbox a wake-up costs about 100 us). CAN id:
// priority<<24 | type<<8 | source (messages); type<<16 | request<<15 | destination<<8 | 1<<7 |
// source (services).
std::vector<Filter> esc_filters(std::uint8_t node_id) {
  const auto message = [](std::uint16_t type) { return Filter{std::uint32_t(type) << 8, 0x00FFFF80u, true}; };
  return {message(RPMCommand::kDataTypeId), message(RawCommand::kDataTypeId), message(GlobalTimeSync::kDataTypeId),
          Filter{(std::uint32_t(node_id) << 8) | 0x8080u, 0x0000FF80u, true}};  // requests to node_id
}

namespace {
SocketCanOptions esc_socket_options(const config::RunConfig& rc, int rotor_index) {
  SocketCanOptions options;
  options.filters = esc_filters(static_cast<std::uint8_t>(rc.esc_node_id_base + rotor_index));
  return options;
}
}  // namespace

int run_esc_node(const node::ProcessContext& context, int rotor_index, bool restarted) {
  const config::RunConfig& rc = context.run.config;
  const config::AirframeFile& af = context.run.airframe;
  std::ostream& log = context.log;
  if (rotor_index < 0 || rotor_index >= af.airframe.n_rotors())
    throw config::ConfigError("--rotor " + std::to_string(rotor_index) + ": " + af.airframe.name + " has rotors 0 to " +
                              std::to_string(af.airframe.n_rotors() - 1));
  SocketCan bus(rc.can_iface, esc_socket_options(rc, rotor_index));
  plant::MotorWiringClient wiring(plant::motor_wiring_address(rc.domain_id, rc.motor_wiring), rotor_index);
  EscNode esc(context.run, rotor_index, restarted, bus, rc.on_telemetry(rotor_index) ? nullptr : &wiring, log);
  if (!esc.configuration_error().empty()) throw config::ConfigError(esc.configuration_error());
  node::Ports none;  // an ESC has no DDS ports
  node::RunOptions o;
  o.run_dir = rc.run_dir;
  return node::run_node(esc, none, o, context.stop, log);
}

EscGroupNode::EscGroupNode(std::vector<EscNode*> escs, std::vector<int> fds, plant::MotorWiringClient* wiring,
                           std::string run_dir)
    : escs_(std::move(escs)),
      wiring_(wiring),
      readable_(std::move(fds)),
      again_(escs_.size(), 1),
      due_(escs_.size(), Clock::time_point::min()),
      run_dir_(std::move(run_dir)) {}

bool EscGroupNode::AnyReadable::wait(std::chrono::nanoseconds timeout) {
  std::array<pollfd, 16> p{};  // an airframe has at most 16 rotors
  const std::size_t n = std::min(fds_.size(), p.size());
  for (std::size_t i = 0; i < n; ++i) p[i] = {fds_[i], POLLIN, 0};
  const auto ms = std::chrono::ceil<std::chrono::milliseconds>(timeout).count();  // 0.3 ms is not a busy poll
  const int ready = ::poll(p.data(), n, static_cast<int>(std::clamp<long long>(ms, 0, 1000)));
  for (std::size_t i = 0; i < n; ++i) readable_[i] = (p[i].revents & POLLIN) != 0;
  return ready > 0;
}

// The ESCs with something to do step (one frame each); the group steps again at once while
// any had a frame, else waits for the first socket with one, at most until the soonest due.
node::Wake EscGroupNode::step(node::Clock::time_point now) {
  ++steps_;
  bool again = false;
  Clock::time_point next = Clock::time_point::max();
  for (std::size_t i = 0; i < escs_.size(); ++i) {
    if (readable_.take(i) || again_[i] || now >= due_[i]) {
      ++esc_steps_;
      const node::Wake w = escs_[i]->step(now);
      again_[i] = w.on == nullptr && w.within == Clock::duration::zero();
      due_[i] = now + w.within;
    }
    again |= again_[i] != 0;
    next = std::min(next, due_[i]);
  }
  if (wiring_ != nullptr) wiring_->flush();
  if (again) return {nullptr, Clock::duration::zero()};
  return {&readable_, std::max(next - now, Clock::duration::zero())};
}

void EscGroupNode::end(node::Clock::time_point) {
  for (const EscNode* e : escs_) {
    nlohmann::json j = nlohmann::json::object();
    e->stats(j);
    j["exit_code"] = 0;
    std::ofstream(run_dir_ + "/" + e->name() + "_stats.json") << j.dump(2) << "\n";
  }
}

void EscGroupNode::stats(nlohmann::json& j) const {
  j["escs"] = escs_.size();
  j["steps"] = steps_;          // wake-ups of the group
  j["esc_steps"] = esc_steps_;  // steps of its ESCs
}

int run_esc_group(const node::ProcessContext& context) {
  const config::RunConfig& rc = context.run.config;
  const config::AirframeFile& af = context.run.airframe;
  std::ostream& log = context.log;
  const int n = af.airframe.n_rotors();
  // Every rotor but the foreign ESCs' (the user's own on the bus); the wired ones share one
  // motor wiring connection: a flush after each step sends every ESC's sample.
  std::vector<int> served, wired;
  for (int i = 0; i < n; ++i) {
    if (std::find(rc.foreign_escs.begin(), rc.foreign_escs.end(), i) != rc.foreign_escs.end()) continue;
    served.push_back(i);
    if (!rc.on_telemetry(i)) wired.push_back(i);
  }
  if (served.empty()) throw config::ConfigError("every rotor's ESC is foreign (foreign_escs): nothing to serve");
  std::optional<plant::MotorWiringClient> wiring;
  if (!wired.empty()) wiring.emplace(plant::motor_wiring_address(rc.domain_id, rc.motor_wiring), wired);
  plant::MotorWiringClient* const wiring_or_none = wiring ? &*wiring : nullptr;
  std::vector<std::unique_ptr<SocketCan>> buses;
  std::vector<std::unique_ptr<EscNode>> escs;
  std::vector<EscNode*> members;
  std::vector<int> fds;
  for (const int i : served) {
    buses.push_back(std::make_unique<SocketCan>(rc.can_iface, esc_socket_options(rc, i)));
    escs.push_back(std::make_unique<EscNode>(context.run, i, false, *buses.back(), rc.on_telemetry(i) ? nullptr : wiring_or_none, log));
    if (!escs.back()->configuration_error().empty()) throw config::ConfigError(escs.back()->configuration_error());
    members.push_back(escs.back().get());
    fds.push_back(buses.back()->fd());
  }
  EscGroupNode group(members, fds, wiring_or_none, rc.run_dir);
  node::Ports none;  // ESCs have no DDS ports
  node::RunOptions o;
  o.run_dir = rc.run_dir;
  return node::run_node(group, none, o, context.stop, log);
}

}  // namespace hil::can
