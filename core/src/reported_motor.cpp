#include "hil/core/reported_motor.hpp"

#include <algorithm>
#include <cmath>

namespace hil::core {

ReportedMotor::ReportedMotor(const Rotor& rotor, const MotorConfig& config, double speed_radps) : model_(rotor, config) {
  model_.reset(speed_radps);
}

void ReportedMotor::set_powered(MotorModel& m, bool powered) const {
  if (!powered && m.state().mode != MotorMode::kFailed) m.fail();
  if (powered && m.state().mode == MotorMode::kFailed) m.restore();
}

void ReportedMotor::tick(double commanded_radps, bool powered, const std::optional<Report>& report, double substep_s,
                         std::span<double> speeds_radps) {
  set_powered(model_, powered);
  model_.command(commanded_radps);
  for (double& w : speeds_radps) {
    model_.step(substep_s);
    w = model_.output_speed_radps();
  }
  if (!report || speeds_radps.empty()) return;
  ++reports_;
  // The report carried to the tick's end: the motor from the reported speed, `age_s` on.
  MotorModel at_end = model_;
  at_end.reset(report->omega_radps);
  set_powered(at_end, powered);
  at_end.command(commanded_radps);
  at_end.step(std::max(0.0, report->age_s));
  const double correction = at_end.output_speed_radps() - speeds_radps.back();
  max_correction_radps_ = std::max(max_correction_radps_, std::abs(correction));
  const auto n = static_cast<double>(speeds_radps.size());
  for (std::size_t s = 0; s < speeds_radps.size(); ++s) {
    speeds_radps[s] = std::max(0.0, speeds_radps[s] + correction * static_cast<double>(s + 1) / n);
  }
  model_ = at_end;
}

}  // namespace hil::core
