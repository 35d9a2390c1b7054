#include "hil/plant/rotor_actuation.hpp"

#include <algorithm>
#include <ostream>

#include "hil/core/failsafe.hpp"

namespace hil::plant {

SilMotors::SilMotors(std::vector<core::MotorModel> motors, std::uint64_t run_seed, double substep_s)
    : motors_(std::move(motors)), substep_s_(substep_s) {
  for (std::size_t i = 0; i < motors_.size(); ++i) rngs_.emplace_back(core::motor_noise_seed(run_seed, static_cast<int>(i)));
}

void SilMotors::begin_tick(std::int64_t, const std::vector<double>& commanded_radps) {
  for (std::size_t i = 0; i < motors_.size(); ++i) motors_[i].command(commanded_radps[i]);
}

void SilMotors::substep(int, std::vector<double>& speeds_radps) {
  for (std::size_t i = 0; i < motors_.size(); ++i) {
    motors_[i].step(substep_s_, &rngs_[i]);
    speeds_radps[i] = motors_[i].effective_speed_radps();
  }
}

WiredMotors::WiredMotors(const config::RunConfig& rc, const std::vector<core::MotorModel>& motors, int substeps,
                         double substep_s, node::Events& events, std::ostream& log)
    : n_(static_cast<int>(motors.size())),
      substep_s_(substep_s),
      lockstep_(rc.time_mode == config::TimeMode::kLockstep),
      late_after_ms_(static_cast<int>(500 * rc.peer_timeout_s)),
      wiring_(motor_wiring_address(rc.domain_id, rc.motor_wiring), n_),
      wired_(n_, substeps, substep_s, core::MotorConfig{}.failure_thrust_half_life_s),
      events_(events),
      log_(log),
      expected_(n_ >= 32 ? ~0u : (1u << n_) - 1),
      motor_flags_(static_cast<std::size_t>(n_), 0) {
  for (int i = 0; i < n_; ++i) {
    const core::MotorModel& m = motors[static_cast<size_t>(i)];
    wired_.reset(i, m.effective_speed_radps());
    if (!rc.on_telemetry(i)) continue;
    // The model between reports: the ESC's own (quantised setpoint), without its noise.
    core::MotorConfig c = m.config();
    c.noise_std_at_max_speed_radps = 0.0;
    on_telemetry_.push_back({i, core::ReportedMotor(m.rotor(), c, m.output_speed_radps()),
                             std::vector<double>(static_cast<size_t>(substeps))});
    expected_ &= ~(1u << i);
  }
}

void WiredMotors::accept_connections() { wiring_.poll(0); }

void WiredMotors::wait_in_lockstep(std::int64_t t_end_ns) {
  const auto t_end_us = static_cast<std::uint64_t>(t_end_ns / 1000);
  for (int i = 0; i < n_; ++i) {
    const MotorWiringServer::Rotor& r = wiring_.rotor(i);
    const std::uint32_t bit = 1u << i;
    if (!r.connected) expected_ &= ~bit;
    if (r.connected && r.has_sample) expected_ |= bit;
  }
  const std::uint32_t missing = wiring_.wait_for(t_end_us, late_after_ms_, ~expected_ | late_);
  for (int i = 0; i < n_; ++i) {
    const std::uint32_t bit = 1u << i;
    const MotorWiringServer::Rotor& r = wiring_.rotor(i);
    if ((late_ & bit) && r.has_sample && r.last.t_end_us >= t_end_us) {
      late_ &= ~bit;
      events_.info(static_cast<std::uint64_t>(t_end_ns), "motor_wiring",
                   "rotor " + std::to_string(i + 1) + ": its ESC drives the motor again");
    }
    if (missing & bit) {
      late_ |= bit;
      events_.warn(static_cast<std::uint64_t>(t_end_ns), "motor_wiring",
                   "rotor " + std::to_string(i + 1) + ": no motor sample from its ESC for " + std::to_string(late_after_ms_) +
                       " ms: the rotor coasts");
      log_ << "plant: rotor " << i + 1 << ": no motor sample for " << late_after_ms_
           << " ms at t = " << 1e-9 * static_cast<double>(t_end_ns) << " s, coasting\n";
    }
  }
}

// The motors' own faults, as the ESCs carry them out: the same events as SIL.
void WiredMotors::report_motor_faults(std::int64_t t_end_ns) {
  for (int i = 0; i < n_; ++i) {
    const MotorWiringServer::Rotor& r = wiring_.rotor(i);
    if (!r.has_sample || r.last.motor_flags == motor_flags_[static_cast<size_t>(i)]) continue;
    const std::uint32_t was = motor_flags_[static_cast<size_t>(i)], now = r.last.motor_flags;
    motor_flags_[static_cast<size_t>(i)] = now;
    const config::FaultKind kind = config::rotor_fault_of_flags(was, now);
    events_.warn(static_cast<std::uint64_t>(t_end_ns), "fault",
                 std::string(config::to_string(kind)) + " rotor " + std::to_string(i + 1));
  }
}

void WiredMotors::begin_tick(std::int64_t t_end_ns, const std::vector<double>& commanded_radps) {
  if (lockstep_) {
    wait_in_lockstep(t_end_ns);
  } else {
    wiring_.poll(0);
  }
  wired_.tick(wiring_, static_cast<std::uint64_t>(t_end_ns / 1000), lockstep_);
  report_motor_faults(t_end_ns);
  if (!on_telemetry_.empty()) fly_on_telemetry(t_end_ns, commanded_radps);
}

// Each rotor on telemetry: its newest report (esc.Status rpm, status_age_us old at the
// telemetry's time) if it is new, the command, and whether its ESC drives the motor.
void WiredMotors::fly_on_telemetry(std::int64_t t_end_ns, const std::vector<double>& commanded_radps) {
  const auto stamp_ns = static_cast<std::int64_t>(telemetry_.sim_time_ns());
  for (OnTelemetry& o : on_telemetry_) {
    const auto k = static_cast<size_t>(o.rotor);
    bool powered = false;
    std::optional<core::ReportedMotor::Report> report;
    if (k < telemetry_.rotors().size()) {
      const msg::RotorTelemetry& r = telemetry_.rotors()[k];
      powered = r.online() && (r.failure_flags() & core::esc_flags::kMotorFailed) == 0;
      const std::int64_t measured_ns = stamp_ns - 1000 * static_cast<std::int64_t>(r.status_age_us());
      if (r.status_age_us() != 0xFFFFFFFFu && measured_ns > o.report_ns) {  // 0xFFFFFFFF: never heard
        o.report_ns = measured_ns;
        const double age_s = 1e-9 * static_cast<double>(std::max<std::int64_t>(0, t_end_ns - measured_ns));
        report = core::ReportedMotor::Report{r.omega_radps(), age_s};
      }
    }
    o.motor.tick(commanded_radps[k], powered, report, substep_s_, o.speeds_radps);
    if (o.report_ns >= 0) {
      const double age_s = 1e-9 * static_cast<double>(t_end_ns - o.report_ns);
      o.age_sum_s += age_s;
      o.age_max_s = std::max(o.age_max_s, age_s);
      ++o.ticks;
    }
  }
}

void WiredMotors::substep(int sub, std::vector<double>& speeds_radps) {
  for (int i = 0; i < n_; ++i) speeds_radps[static_cast<size_t>(i)] = wired_.speed_radps(sub, i);
  for (const OnTelemetry& o : on_telemetry_) speeds_radps[static_cast<size_t>(o.rotor)] = o.speeds_radps[static_cast<size_t>(sub)];
}

void WiredMotors::stats(nlohmann::json& j) const {
  nlohmann::json w = nlohmann::json::array();
  for (int i = 0; i < n_; ++i) {
    const MotorWiringServer::Rotor& r = wiring_.rotor(i);
    w.push_back({{"rotor", i + 1}, {"samples", r.samples}, {"connects", r.connects}, {"disconnects", r.disconnects}});
  }
  j["motor_wiring"] = w;
  j["motor_wiring_bad_messages"] = wiring_.bad_messages();
  if (on_telemetry_.empty()) return;  // runs with every ESC wired unchanged
  nlohmann::json t = nlohmann::json::array();
  for (const OnTelemetry& o : on_telemetry_) {
    t.push_back({{"rotor", o.rotor + 1},
                 {"reports", o.motor.reports()},
                 {"age_mean_ms", o.ticks > 0 ? 1e3 * o.age_sum_s / static_cast<double>(o.ticks) : 0.0},
                 {"age_max_ms", 1e3 * o.age_max_s},
                 {"max_correction_radps", o.motor.max_correction_radps()}});
  }
  j["rotors_on_telemetry"] = t;
}

}  // namespace hil::plant
