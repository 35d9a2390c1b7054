#include "hil/can/virtual_esc.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace hil::can {

namespace {
constexpr double kRadpsPerRpm = 2.0 * std::numbers::pi / 60.0;

std::uint64_t period_us(double rate_hz) { return rate_hz > 0 ? static_cast<std::uint64_t>(std::llround(1e6 / rate_hz)) : 0; }
}  // namespace

VirtualEsc::VirtualEsc(const core::Rotor& rotor, const core::MotorConfig& motor, const VirtualEscConfig& config,
                       std::uint64_t seed)
    : motor_(rotor, motor), cfg_(config), rng_(seed), rx_(config.node_id) {
  rx_.add_type<RPMCommand>();
  rx_.add_type<RawCommand>();
  rx_.add_type<GlobalTimeSync>();
  rx_.add_type<GetNodeInfoRequest>();
}

std::uint32_t VirtualEsc::status_flags() const {
  std::uint32_t f = core::motor_failure_flags(motor_.state());
  if (timed_out_) f |= esc_flags::kCommandTimeout;
  if (speed_limited_) f |= esc_flags::kSpeedLimited;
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

template <typename T>
void VirtualEsc::send(const T& msg, std::uint8_t& transfer_id, std::uint8_t destination, std::uint8_t response_tid) {
  TxFrames frames;
  const std::uint8_t tid = T::kKind == TransferKind::kResponse ? response_tid : transfer_id;
  if (encode_frames(msg, make_header<T>(cfg_.priority, cfg_.node_id, tid, destination), frames) == TxResult::kOk) {
    queue(frames.view());
  }
  if (T::kKind != TransferKind::kResponse) transfer_id = static_cast<std::uint8_t>((transfer_id + 1) & kTransferIdMask);
}

void VirtualEsc::handle(const Transfer& t) {
  if (t.kind == TransferKind::kMessage && t.data_type_id == RPMCommand::kDataTypeId) {
    RPMCommand cmd;
    if (!decode(t.payload_view(), cmd) || cmd.count <= cfg_.esc_index) return;
    const std::int32_t rpm = cmd.rpm[cfg_.esc_index];
    if (rpm < 0) ++invalid_commands_;  // rotors spin one way: a reverse command stops it
    const double w = std::max(0, rpm) * kRadpsPerRpm;
    speed_limited_ = w > 0 && (w < motor_.rotor().min_speed_radps || w > motor_.rotor().max_speed_radps);
    motor_.command(w);
  } else if (t.kind == TransferKind::kMessage && t.data_type_id == RawCommand::kDataTypeId) {
    RawCommand cmd;
    if (!decode(t.payload_view(), cmd) || cmd.count <= cfg_.esc_index) return;
    const std::int16_t raw = cmd.cmd[cfg_.esc_index];
    if (raw < 0) ++invalid_commands_;
    // RawCommand: 0..8191 is 0..100 % of the speed range.
    const double w = std::max<std::int16_t>(0, raw) / static_cast<double>(RawCommand::kCommandMax) *
                     motor_.rotor().max_speed_radps;
    speed_limited_ = false;
    motor_.command(w);
  } else if (t.kind == TransferKind::kMessage && t.data_type_id == GlobalTimeSync::kDataTypeId) {
    GlobalTimeSync sync;
    if (!decode(t.payload_view(), sync)) return;
    // Lockstep: the bridge carries the simulation time to advance to (docs/dronecan.md).
    last_sync_us_ = sync.previous_transmission_timestamp_usec;
    if (join_at_first_sync_) {  // restarted on a running bus: its clock starts there, at rest
      join_at_first_sync_ = false;
      t_us_ = last_sync_us_;
      if (have_command_) last_command_us_ = t_us_;
    }
    return;
  } else if (t.kind == TransferKind::kRequest && t.data_type_id == GetNodeInfoRequest::kDataTypeId) {
    GetNodeInfoResponse r;
    r.status.uptime_sec = static_cast<std::uint32_t>(t_us_ / 1'000'000);
    r.status.health = (status_flags() & esc_flags::kMotorFailed) ? NodeStatus::kHealthCritical : NodeStatus::kHealthOk;
    r.software_version.major = 0;
    r.software_version.minor = 1;
    r.set_name("org.hil.virtual_esc");
    std::uint8_t unused = 0;
    send(r, unused, t.source_node_id, t.transfer_id);
    return;
  } else {
    return;
  }
  last_command_us_ = t.timestamp_us;
  have_command_ = true;
  timed_out_ = false;
}

void VirtualEsc::on_frame(const Frame& frame, std::uint64_t now_us) {
  if (rx_.accept(frame, now_us, transfer_) == RxResult::kTransferComplete) {
    const bool sync = transfer_.data_type_id == GlobalTimeSync::kDataTypeId;
    handle(transfer_);
    if (sync && last_sync_us_ > t_us_) advance_to(last_sync_us_);
  }
}

void VirtualEsc::advance_to(std::uint64_t t_us) {
  const std::uint64_t sub_us = std::max<std::uint64_t>(1, period_us(cfg_.physics_rate_hz));
  while (t_us_ < t_us) {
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
  }
  last_speed_radps_ = motor_.output_speed_radps();

  if (t_us_ >= next_status_us_) {
    // On the grid of the Status period, where the bridge expects it (also after a restart).
    next_status_us_ = (t_us_ / period_us(cfg_.status_rate_hz) + 1) * period_us(cfg_.status_rate_hz);
    // The speed is measured over the Status period, as an ESC counts commutations: the plant
    // flies on these reports, and a single noisy sample held for 10 ms would shake the frame
    // with ~20x the low-frequency noise power of the motor itself.
    const double measured_radps = speed_integral_s_ > 0 ? speed_integral_rad_ / speed_integral_s_ : last_speed_radps_;
    speed_integral_rad_ = speed_integral_s_ = 0;
    const core::BldcOutput e =
        core::bldc_electrical(cfg_.bldc, measured_radps, speed_rate_radps2_, motor_.rotor().c_tau_Nms2);
    EscStatus s;
    s.error_count = error_count_ + invalid_commands_ + static_cast<std::uint32_t>(rx_.counters().dropped());
    s.voltage_v = static_cast<float>(cfg_.bldc.supply_V - cfg_.bldc.R_ohm * e.current_A);
    s.current_a = static_cast<float>(e.current_A);
    s.temperature_k = 298.15f;
    s.rpm = static_cast<std::int32_t>(std::lround(measured_radps / kRadpsPerRpm));
    s.power_rating_pct = static_cast<std::uint8_t>(
        std::clamp(std::lround(100.0 * measured_radps / motor_.rotor().max_speed_radps), 0l, 127l));
    s.esc_index = cfg_.esc_index;
    send(s, tid_status_);
  }
  // A change of the failure flags is sent at once (the 10 Hz rate alone would delay the
  // detection by up to 100 ms; seed 000 polls the flags every 10 ms).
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
  if (t_us_ >= next_node_status_us_) {
    next_node_status_us_ = t_us_ + period_us(cfg_.node_status_rate_hz);
    NodeStatus n;
    n.uptime_sec = static_cast<std::uint32_t>(t_us_ / 1'000'000);
    const std::uint32_t f = status_flags();
    n.health = (f & esc_flags::kMotorFailed)                                     ? NodeStatus::kHealthCritical
               : (f & (esc_flags::kCommandTimeout | esc_flags::kDegraded | esc_flags::kStuck)) ? NodeStatus::kHealthWarning
                                                                                           : NodeStatus::kHealthOk;
    n.mode = NodeStatus::kModeOperational;
    send(n, tid_node_status_);
  }
}

}  // namespace hil::can
