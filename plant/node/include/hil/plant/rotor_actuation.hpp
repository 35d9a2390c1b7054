// What turns the plant's propellers, behind one interface: in SIL the plant's own motor
// models (seed 000 Sec. VII, the same model and noise seed as the virtual ESCs'), in HIL the
// virtual ESCs' motors over the motor wiring (plant/wiring), at every physics substep.
#pragma once

#include <cstdint>
#include <iosfwd>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>
#include <vector>

#include "hil/config/run_config.hpp"
#include "hil/core/motor.hpp"
#include "hil/core/reported_motor.hpp"
#include "hil/node/topics.hpp"
#include "hil/node/events.hpp"
#include "hil/plant/motor_wiring.hpp"

namespace hil::plant {

class RotorActuation {
 public:
  virtual ~RotorActuation() = default;
  // The tick ending at t_end_ns starts: SIL takes the controller's commanded speeds; HIL
  // collects the ESCs' substeps of the tick (lockstep: waits for them, bounded).
  virtual void begin_tick(std::int64_t t_end_ns, const std::vector<double>& commanded_radps) = 0;
  // The propellers' effective speeds at physics substep `sub` of the tick.
  virtual void substep(int sub, std::vector<double>& speeds_radps) = 0;
  virtual void stats(nlohmann::json& j) const { (void)j; }
};

// SIL: the plant runs the shared motor model, one per rotor, each with its own noise stream.
class SilMotors final : public RotorActuation {
 public:
  SilMotors(std::vector<core::MotorModel> motors, std::uint64_t run_seed, double substep_s);
  void begin_tick(std::int64_t t_end_ns, const std::vector<double>& commanded_radps) override;
  void substep(int sub, std::vector<double>& speeds_radps) override;
  std::vector<core::MotorModel>& motors() { return motors_; }

 private:
  std::vector<core::MotorModel> motors_;
  std::vector<std::mt19937_64> rngs_;  // seeded as the virtual ESCs' (HIL and SIL share the noise)
  double substep_s_;
};

// HIL: the ESCs' motors. A wired rotor (motor wiring): lockstep, waits for its ESC's
// substeps up to the tick's end; one that does not deliver within half the peer timeout
// (frozen) is late, and its rotor coasts until it delivers again; a killed ESC's rotor coasts
// at once (its connection closed); a restarted ESC is waited for from its first sample on.
// A rotor on telemetry (RunConfig::unwired_rotors, foreign_escs): flown on what its ESC
// reports in the bridge's telemetry, the command driving the motor model between reports
// (core::ReportedMotor).
class WiredMotors final : public RotorActuation {
 public:
  WiredMotors(const config::RunConfig& rc, const std::vector<core::MotorModel>& motors, int substeps, double substep_s,
              node::Events& events, std::ostream& log);
  // Every wired ESC connected (the plant's readiness in HIL; rotors on telemetry have none).
  void accept_connections();  // takes the ESCs' connections (never blocks)
  int connected() const { return wiring_.connected_count(); }
  bool all_connected() const { return connected() == wired(); }
  int wired() const { return n_ - static_cast<int>(on_telemetry_.size()); }
  // The bridge's newest telemetry (its reports for the rotors on telemetry).
  void telemetry(const msg::EscTelemetry& t) { telemetry_ = t; }
  void begin_tick(std::int64_t t_end_ns, const std::vector<double>& commanded_radps) override;
  void substep(int sub, std::vector<double>& speeds_radps) override;
  void stats(nlohmann::json& j) const override;

 private:
  void wait_in_lockstep(std::int64_t t_end_ns);
  void report_motor_faults(std::int64_t t_end_ns);
  void fly_on_telemetry(std::int64_t t_end_ns, const std::vector<double>& commanded_radps);

  const int n_;
  const double substep_s_;
  const bool lockstep_;
  const int late_after_ms_;
  MotorWiringServer wiring_;
  WiredRotors wired_;
  node::Events& events_;
  std::ostream& log_;
  std::uint32_t expected_, late_ = 0;
  std::vector<std::uint32_t> motor_flags_;
  // Rotors on telemetry: which, their motor models, this tick's speeds [rotor][substep], the
  // time of the report each flies on, and the age of that report at each tick's end.
  struct OnTelemetry {
    int rotor;
    core::ReportedMotor motor;
    std::vector<double> speeds_radps;
    std::int64_t report_ns = -1;
    double age_sum_s = 0.0, age_max_s = 0.0;
    std::uint64_t ticks = 0;
  };
  std::vector<OnTelemetry> on_telemetry_;
  msg::EscTelemetry telemetry_;
};

}  // namespace hil::plant
