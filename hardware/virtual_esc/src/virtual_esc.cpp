#include "hil/virtual_esc/virtual_esc.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <type_traits>

namespace hil::can {

namespace {
using core::kRadpsPerRpm;

std::uint64_t period_us(double rate_hz) { return rate_hz > 0 ? static_cast<std::uint64_t>(std::llround(1e6 / rate_hz)) : 0; }
}  // namespace

VirtualEsc::VirtualEsc(const core::Rotor& rotor, const core::MotorConfig& motor, const VirtualEscConfig& config,
                       std::uint64_t seed)
    : motor_(rotor, motor), cfg_(config), rng_(seed), rx_(config.node_id) {
  rx_.add_type<RPMCommand>();
  rx_.add_type<RawCommand>();
  rx_.add_type<GlobalTimeSync>();
  rx_.add_type<GetNodeInfoRequest>();
  rx_.add_type<ParamGetSetRequest>();
  rx_.add_type<ParamExecuteOpcodeRequest>();
  rx_.add_type<RestartNodeRequest>();
  defaults_ = {double(cfg_.esc_index), double(cfg_.node_id), 1e-3 * static_cast<double>(cfg_.command_timeout_us),
               cfg_.status_rate_hz, cfg_.status_extended_rate_hz};
  params_ = saved_ = defaults_;
}

void VirtualEsc::apply_params(const EscParamValues& v) {
  params_ = v;
  cfg_.esc_index = static_cast<std::uint8_t>(v[std::size_t(EscParam::kEscIndex)]);
  cfg_.node_id = static_cast<std::uint8_t>(v[std::size_t(EscParam::kNodeId)]);
  rx_.set_local_node_id(cfg_.node_id);
  cfg_.command_timeout_us = static_cast<std::uint64_t>(std::llround(1e3 * v[std::size_t(EscParam::kCommandTimeoutMs)]));
  cfg_.status_rate_hz = v[std::size_t(EscParam::kStatusRateHz)];
  cfg_.status_extended_rate_hz = v[std::size_t(EscParam::kStatusExtendedRateHz)];
}

std::uint32_t VirtualEsc::status_flags() const {
  std::uint32_t f = core::motor_failure_flags(motor_.state());
  if (timed_out_) f |= esc_flags::kCommandTimeout;
  if (speed_limited_) f |= esc_flags::kSpeedLimited;
  if (initializing()) f |= esc_flags::kInitializing;
  return f;
}

void VirtualEsc::queue(std::span<const Frame> frames) {
  for (const Frame& f : frames) {
    if (out_count_ < out_.size()) {
      out_[out_count_++] = f;
    } else {
      ++dropped_tx_;
    }
  }
}

std::uint64_t VirtualEsc::errors_since_start() const {
  return rx_errors_ + rx_.counters().transfers_abandoned + malformed_ + invalid_commands_ + dropped_tx_;
}

std::uint32_t VirtualEsc::error_count() const {
  return static_cast<std::uint32_t>(std::min<std::uint64_t>(errors_since_start() - errors_at_restart_, 0xFFFFFFFFu));
}

template <typename T>
void VirtualEsc::send(const T& msg, std::uint8_t& transfer_id, std::uint8_t destination, std::uint8_t response_tid,
                      std::uint8_t response_priority) {
  TxFrames frames;
  const bool response = T::kKind == TransferKind::kResponse;
  const std::uint8_t tid = response ? response_tid : transfer_id;
  // Priorities (hil/can/priorities.hpp): a response goes at its request's priority.
  const std::uint8_t prio = response                        ? response_priority
                            : std::is_same_v<T, NodeStatus> ? cfg_.node_status_priority
                                                            : cfg_.status_priority;
  if (encode_frames(msg, make_header<T>(prio, cfg_.node_id, tid, destination), frames) == TxResult::kOk) {
    queue(frames.view());
  }
  if (T::kKind != TransferKind::kResponse) transfer_id = static_cast<std::uint8_t>((transfer_id + 1) & kTransferIdMask);
}

// A command for this ESC (true: obeyed). From a node not in command_sources: counted, not obeyed.
bool VirtualEsc::handle_command(const Transfer& t) {
  const bool rpm = t.data_type_id == RPMCommand::kDataTypeId;
  if (!rpm && t.data_type_id != RawCommand::kDataTypeId) return false;
  if (cfg_.command_sources.any() && !cfg_.command_sources.test(t.source_node_id & 0x7F)) {
    ++commands_rejected_;
    last_rejected_source_ = t.source_node_id;
    return false;
  }
  double w = 0.0;
  if (rpm) {
    RPMCommand cmd;
    if (!decode(t.payload_view(), cmd)) return ++malformed_, false;
    if (cmd.count <= cfg_.esc_index) return false;  // a command for fewer ESCs: none for this one
    const std::int32_t v = cmd.rpm[cfg_.esc_index];
    if (v < 0) ++invalid_commands_;  // rotors spin one way: a reverse command stops it
    w = std::max(0, v) * kRadpsPerRpm;
    speed_limited_ = w > 0 && (w < motor_.rotor().min_speed_radps || w > motor_.rotor().max_speed_radps);
  } else {
    RawCommand cmd;
    if (!decode(t.payload_view(), cmd)) return ++malformed_, false;
    if (cmd.count <= cfg_.esc_index) return false;
    const std::int16_t raw = cmd.cmd[cfg_.esc_index];
    if (raw < 0) ++invalid_commands_;
    // RawCommand: 0..8191 is 0..100 % of the speed range.
    w = std::max<std::int16_t>(0, raw) / static_cast<double>(RawCommand::kCommandMax) * motor_.rotor().max_speed_radps;
    speed_limited_ = false;
  }
  if (initializing()) {  // after a RestartNode: not yet
    ++commands_while_initializing_;
    return false;
  }
  motor_.command(w);
  return true;
}

void VirtualEsc::handle_time_sync(const Transfer& t) {
  GlobalTimeSync sync;
  if (!decode(t.payload_view(), sync)) {
    ++malformed_;
    return;
  }
  if (!cfg_.lockstep) {  // a real master's time: not this ESC's clock
    ++syncs_ignored_;
    return;
  }
  // Lockstep: the bridge carries the simulation time to advance to (docs/dronecan.md).
  last_sync_us_ = sync.previous_transmission_timestamp_usec;
  if (join_at_first_sync_) {  // restarted on a running bus: its clock starts there, at rest
    join_at_first_sync_ = false;
    t_us_ = last_sync_us_;
    if (have_command_) last_command_us_ = t_us_;
  }
}

void VirtualEsc::handle(const Transfer& t) {
  if (t.kind == TransferKind::kMessage) {
    if (t.data_type_id == GlobalTimeSync::kDataTypeId) {
      handle_time_sync(t);
    } else if (handle_command(t)) {
      last_command_us_ = t.timestamp_us;
      have_command_ = true;
      timed_out_ = false;
    }
    return;
  }
  if (t.kind != TransferKind::kRequest) return;
  switch (t.data_type_id) {
    case GetNodeInfoRequest::kDataTypeId: answer_node_info(t); break;
    case ParamGetSetRequest::kDataTypeId: handle_get_set(t); break;
    case ParamExecuteOpcodeRequest::kDataTypeId: handle_execute_opcode(t); break;
    case RestartNodeRequest::kDataTypeId: handle_restart(t); break;
    default: break;  // the receiver accepts no other request type
  }
}

void VirtualEsc::answer_node_info(const Transfer& t) {
  GetNodeInfoResponse r;
  r.status.uptime_sec = static_cast<std::uint32_t>((t_us_ - uptime_from_us_) / 1'000'000);
  r.status.health = core::esc_health(status_flags());
  r.status.mode = initializing() ? NodeStatus::kModeInitialization : NodeStatus::kModeOperational;
  r.software_version.major = cfg_.software_major;
  r.software_version.minor = cfg_.software_minor;
  r.hardware_version.major = 1;
  r.hardware_version.unique_id = cfg_.unique_id;
  r.set_name("org.hil.virtual_esc");
  std::uint8_t unused = 0;
  send(r, unused, t.source_node_id, t.transfer_id, t.priority);
}

namespace {
// The DSDL's member for the parameter's type: int64 for integers, float32 for rates.
ParamValue param_value(const EscParamSpec& spec, double v) {
  return spec.integer ? ParamValue::integer(std::llround(v)) : ParamValue::real(static_cast<float>(v));
}
ParamNumericValue numeric_value(const EscParamSpec& spec, double v) {
  return spec.integer ? ParamNumericValue::integer(std::llround(v)) : ParamNumericValue::real(static_cast<float>(v));
}
}  // namespace

void VirtualEsc::note(ServiceEvent::Kind kind, const Transfer& t, std::size_t param, double value) {
  last_event_ = {kind, static_cast<std::uint8_t>(param), value, t.source_node_id, t_us_};
  ++service_events_;
}

// param.GetSet (DSDL: a value the node cannot take leaves the parameter as it was, and the
// response says so by carrying the actual value). Integers take int64; rates float32 or int64.
void VirtualEsc::handle_get_set(const Transfer& t) {
  ParamGetSetRequest req;
  if (!decode(t.payload_view(), req)) {
    ++malformed_;
    return;
  }
  std::size_t i = req.index;
  if (req.name.length > 0) {
    i = kEscParams.size();
    for (std::size_t k = 0; k < kEscParams.size(); ++k) {
      if (kEscParams[k].name == req.name.view()) i = k;
    }
  }
  ParamGetSetResponse r;  // empty value and name: no such parameter
  EscParamValues next = params_;
  if (i < kEscParams.size()) {
    const EscParamSpec& spec = kEscParams[i];
    if (req.value.tag != ParamValue::Tag::kEmpty) {
      const bool integer = req.value.tag == ParamValue::Tag::kInteger;
      const double v = integer ? static_cast<double>(req.value.integer_value) : static_cast<double>(req.value.real_value);
      const bool ok = (integer || (!spec.integer && req.value.tag == ParamValue::Tag::kReal)) && std::isfinite(v) &&
                      v >= spec.min && v <= spec.max;
      if (ok) next[i] = spec.integer ? std::round(v) : v;
      note(ok ? ServiceEvent::Kind::kParamSet : ServiceEvent::Kind::kParamRejected, t, i, v);
    }
    r.value = param_value(spec, next[i]);
    r.default_value = param_value(spec, defaults_[i]);
    r.max_value = numeric_value(spec, spec.max);
    r.min_value = numeric_value(spec, spec.min);
    r.name.set(spec.name);
  }
  std::uint8_t unused = 0;
  send(r, unused, t.source_node_id, t.transfer_id, t.priority);  // from the node id it was asked at
  if (next != params_) apply_params(next);
}

void VirtualEsc::handle_execute_opcode(const Transfer& t) {
  ParamExecuteOpcodeRequest req;
  if (!decode(t.payload_view(), req)) {
    ++malformed_;
    return;
  }
  ParamExecuteOpcodeResponse r;
  r.ok = req.opcode == ParamExecuteOpcodeRequest::kOpcodeSave || req.opcode == ParamExecuteOpcodeRequest::kOpcodeErase;
  if (req.opcode == ParamExecuteOpcodeRequest::kOpcodeSave) saved_ = params_;
  if (req.opcode == ParamExecuteOpcodeRequest::kOpcodeErase) saved_ = defaults_;  // in effect at the next restart
  if (r.ok) note(req.opcode == ParamExecuteOpcodeRequest::kOpcodeSave ? ServiceEvent::Kind::kSave : ServiceEvent::Kind::kErase, t);
  std::uint8_t unused = 0;
  send(r, unused, t.source_node_id, t.transfer_id, t.priority);
}

void VirtualEsc::handle_restart(const Transfer& t) {
  RestartNodeRequest req;
  if (!decode(t.payload_view(), req)) {
    ++malformed_;
    return;
  }
  RestartNodeResponse r;
  r.ok = req.magic_number == RestartNodeRequest::kMagicNumber;  // DSDL: reject any other number
  note(r.ok ? ServiceEvent::Kind::kRestart : ServiceEvent::Kind::kRestartRejected, t);
  std::uint8_t unused = 0;
  send(r, unused, t.source_node_id, t.transfer_id, t.priority);
  if (r.ok) restart();
}

// The ESC's software starts again: saved parameters, motor output stopped (a failed motor
// stays failed: that is hardware), no command, uptime and error count from 0, INITIALIZATION.
void VirtualEsc::restart() {
  ++restarts_;
  apply_params(saved_);
  motor_.command(0.0);
  have_command_ = timed_out_ = speed_limited_ = false;
  uptime_from_us_ = t_us_;
  operational_at_us_ = t_us_ + kRestartInitialization_us;
  announce_operational_ = true;
  errors_at_restart_ = errors_since_start();
  next_node_status_us_ = t_us_;  // NodeStatus INITIALIZATION at the next grid point
}

void VirtualEsc::on_frame(const Frame& frame, std::uint64_t now_us) {
  const RxResult r = rx_.accept(frame, now_us, transfer_);
  if (is_receive_error(r) && (heard_transfer_ || r != RxResult::kMissingStart)) ++rx_errors_;
  if (r == RxResult::kTransferComplete) {
    heard_transfer_ = true;
    const bool sync = transfer_.data_type_id == GlobalTimeSync::kDataTypeId;
    handle(transfer_);
    if (sync && last_sync_us_ > t_us_) advance_to(last_sync_us_);
  }
}

bool VirtualEsc::schedule(const ScheduledMotorFault& fault) {
  if (fault_count_ == faults_.size() || (fault_count_ > 0 && fault.t_us < faults_[fault_count_ - 1].t_us)) return false;
  faults_[fault_count_++] = fault;
  return true;
}

void VirtualEsc::apply_due_faults() {
  for (; next_fault_ < fault_count_ && faults_[next_fault_].t_us <= t_us_; ++next_fault_) {
    const ScheduledMotorFault& f = faults_[next_fault_];
    motor_.apply(f.fault);
  }
}

void VirtualEsc::advance_to(std::uint64_t t_us) {
  const std::uint64_t sub_us = std::max<std::uint64_t>(1, period_us(cfg_.physics_rate_hz));
  while (t_us_ < t_us) {
    apply_due_faults();
    const std::uint64_t step_us = std::min(sub_us, t_us - t_us_);
    // Like AP_Periph: no command for 200 ms and the output goes to zero.
    if (have_command_ && !timed_out_ && t_us_ - last_command_us_ > cfg_.command_timeout_us) {
      timed_out_ = true;
      motor_.command(0.0);
    }
    const double before = motor_.output_speed_radps();
    motor_.step(1e-6 * static_cast<double>(step_us), &rng_);
    speed_rate_radps2_ = (motor_.output_speed_radps() - before) / (1e-6 * static_cast<double>(step_us));
    speed_integral_rad_ += motor_.output_speed_radps() * 1e-6 * static_cast<double>(step_us);
    speed_integral_s_ += 1e-6 * static_cast<double>(step_us);
    t_us_ += step_us;
    if (substep_count_ == substeps_.size()) {  // not taken since: keep the newest
      std::copy(substeps_.begin() + 1, substeps_.end(), substeps_.begin());
      --substep_count_;
      ++substeps_lost_;
    }
    substeps_[substep_count_++] = motor_.effective_speed_radps();
  }
  apply_due_faults();
  last_speed_radps_ = motor_.output_speed_radps();

  send_telemetry();
}

  // Everything the ESC sends goes out on the grid of the Status period, with the Status last:
  // in lockstep the bridge waits for each due Status, and by then (one sender, frames in
  // order) it has every other frame of that time too, so what it reports does not depend on
  // how the processes happen to be scheduled. A change of the failure flags goes out at the
  // next grid point (at most 10 ms: seed 000 polls the flags every 10 ms, Sec. VI-A).
void VirtualEsc::send_telemetry() {
  if (t_us_ < next_status_us_) return;
  // On the grid of the Status period, where the bridge expects it (also after a restart).
  // Grid points the ESC's clock passed without a step (real time: the process not run for
  // more than a period) get no Status of their own: counted.
  const std::uint64_t period = period_us(cfg_.status_rate_hz);
  if (status_sent_ > 0) status_skipped_ += (t_us_ - next_status_us_) / period;
  ++status_sent_;
  next_status_us_ = (t_us_ / period + 1) * period;
  if (t_us_ >= next_status_ext_us_ || status_flags() != last_flags_sent_) {
    last_flags_sent_ = status_flags();
    next_status_ext_us_ = t_us_ + period_us(cfg_.status_extended_rate_hz);
    EscStatusExtended x;
    const double w_max = motor_.rotor().max_speed_radps;
    x.input_pct = static_cast<std::uint8_t>(std::clamp(std::lround(100.0 * motor_.state().setpoint_radps / w_max), 0l, 100l));
    x.output_pct = static_cast<std::uint8_t>(std::clamp(std::lround(100.0 * last_speed_radps_ / w_max), 0l, 100l));
    x.motor_temperature_degc = 25;
    x.status_flags = status_flags();
    x.esc_index = cfg_.esc_index;
    send(x, tid_status_ext_);
  }
  if (announce_operational_ && !initializing()) {  // the end of a restart's initialisation
    announce_operational_ = false;
    next_node_status_us_ = t_us_;
  }
  if (t_us_ >= next_node_status_us_) {
    next_node_status_us_ = t_us_ + period_us(cfg_.node_status_rate_hz);
    NodeStatus n;
    n.uptime_sec = static_cast<std::uint32_t>((t_us_ - uptime_from_us_) / 1'000'000);
    n.health = core::esc_health(status_flags());
    n.mode = initializing() ? NodeStatus::kModeInitialization : NodeStatus::kModeOperational;
    send(n, tid_node_status_);
  }
  // The speed is measured over the Status period, as an ESC counts commutations (a flight
  // controller that flew on single noisy samples held for 10 ms would shake the frame).
  const double measured_radps = speed_integral_s_ > 0 ? speed_integral_rad_ / speed_integral_s_ : last_speed_radps_;
  speed_integral_rad_ = speed_integral_s_ = 0;
  const core::BldcOutput e = core::bldc_electrical(cfg_.bldc, measured_radps, speed_rate_radps2_, motor_.rotor().c_tau_Nms2);
  EscStatus s;
  s.error_count = error_count();
  s.voltage_v = static_cast<float>(cfg_.bldc.supply_V - cfg_.bldc.R_ohm * e.current_A);
  s.current_a = static_cast<float>(e.current_A);
  s.temperature_k = 298.15f;
  s.rpm = static_cast<std::int32_t>(std::lround(measured_radps / kRadpsPerRpm));
  s.power_rating_pct =
      static_cast<std::uint8_t>(std::clamp(std::lround(100.0 * measured_radps / motor_.rotor().max_speed_radps), 0l, 127l));
  s.esc_index = cfg_.esc_index;
  send(s, tid_status_);
}

}  // namespace hil::can
