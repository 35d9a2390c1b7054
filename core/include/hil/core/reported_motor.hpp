// A rotor the plant knows only from what its ESC reports: an ESC not wired to the plant (a
// real one on a bench, another stack's; docs/dronecan.md "ESCs not wired to the plant").
// Between reports it is the seed 000 Sec. VII motor (MotorModel: 1/(1 + T s), noise-free)
// driven by the controller's command; each report (esc.Status rpm, measured `age_s` before
// the tick's end) is carried to the tick's end by the same model and replaces the prediction
// there, the difference spread over the tick's substeps so that the propeller never jumps.
// An ESC that reports its motor failed, or went offline, drives nothing: the rotor coasts
// (Sec. VII item 3), still corrected by the reports that come.
#pragma once

#include <cstdint>
#include <optional>
#include <span>

#include "hil/core/motor.hpp"

namespace hil::core {

class ReportedMotor {
 public:
  struct Report {
    double omega_radps = 0.0;
    double age_s = 0.0;  // how long before the end of the tick the ESC measured it
  };
  ReportedMotor(const Rotor& rotor, const MotorConfig& config, double speed_radps);
  // One tick of speeds.size() substeps of substep_s: the speed at the end of each, into
  // `speeds_radps`. `powered`: the ESC drives the motor (not failed, online). Never allocates.
  void tick(double commanded_radps, bool powered, const std::optional<Report>& report, double substep_s,
            std::span<double> speeds_radps);
  double speed_radps() const { return model_.output_speed_radps(); }
  std::uint64_t reports() const { return reports_; }
  // The largest correction a report made (|reported - predicted| at the tick's end).
  double max_correction_radps() const { return max_correction_radps_; }

 private:
  void set_powered(MotorModel& m, bool powered) const;

  MotorModel model_;
  std::uint64_t reports_ = 0;
  double max_correction_radps_ = 0.0;
};

}  // namespace hil::core
