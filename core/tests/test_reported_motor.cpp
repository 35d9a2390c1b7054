// ReportedMotor: a rotor flown on its ESC's reports (an ESC not wired to the plant). Checked
// against the closed-form first-order response and the Sec. VII decay, not against the model.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <numbers>

#include "hil/core/reported_motor.hpp"
#include "tilt_hex_rotor.hpp"

using namespace hil::core;
using hil::core::testing::tilt_hex_rotor;

namespace {

constexpr double kSubstep_s = 0.0005;  // 2 kHz physics, 4 substeps a 500 Hz tick
constexpr double kT_s = 0.005;         // the Tilt-Hex rotor's time constant

MotorConfig exact() {
  MotorConfig c;
  c.quantization_bits = 0;
  c.noise_std_at_max_speed_radps = 0.0;
  return c;
}

// A first-order motor from w0 toward c after t seconds (time constant T).
double first_order(double w0, double c, double t, double T) { return c + (w0 - c) * std::exp(-t / T); }

}  // namespace

TEST(ReportedMotor, WithoutReportsTheRotorFollowsTheCommandThroughTheSeed000Motor) {
  ReportedMotor m(tilt_hex_rotor(), exact(), 400.0);
  std::array<double, 4> speeds{};
  for (int k = 0; k < 5; ++k) m.tick(600.0, true, std::nullopt, kSubstep_s, speeds);
  EXPECT_NEAR(speeds[3], first_order(400.0, 600.0, 20 * kSubstep_s, kT_s), 1e-9);
  EXPECT_NEAR(speeds[0], first_order(400.0, 600.0, 17 * kSubstep_s, kT_s), 1e-9);
  EXPECT_EQ(m.reports(), 0u);
}

// A real motor slower than the model (T = 20 ms), reported every 10 ms (100 Hz esc.Status):
// at every report the plant's rotor is exactly the reported speed, and between reports it
// never jumps by more than the correction spread over the tick.
TEST(ReportedMotor, EachReportCorrectsThePredictionAtTheTickEndWithoutAJump) {
  constexpr double kRealT_s = 0.020;
  ReportedMotor m(tilt_hex_rotor(), exact(), 400.0);
  std::array<double, 4> speeds{};
  double previous = 400.0, max_jump = 0.0;
  for (int k = 0; k < 50; ++k) {
    const double t_end = (k + 1) * 4 * kSubstep_s;
    const double real = first_order(400.0, 600.0, t_end, kRealT_s);
    std::optional<ReportedMotor::Report> report;
    if ((k + 1) % 5 == 0) report = ReportedMotor::Report{real, 0.0};
    m.tick(600.0, true, report, kSubstep_s, speeds);
    if (report) {
      EXPECT_NEAR(speeds[3], real, 1e-9) << "tick " << k;
    }
    for (double w : speeds) {
      max_jump = std::max(max_jump, std::abs(w - previous));
      previous = w;
    }
  }
  EXPECT_EQ(m.reports(), 10u);
  // The slower real motor needed corrections of tens of rad/s; none reached the propeller
  // at once: a step is at most the model's own first substep from 400 toward 600 rad/s plus a
  // quarter (one substep's share) of the largest correction.
  EXPECT_GT(m.max_correction_radps(), 50.0);
  EXPECT_LE(max_jump, (600.0 - 400.0) * (1.0 - std::exp(-kSubstep_s / kT_s)) + m.max_correction_radps() / 4 + 1e-9);
  EXPECT_LT(max_jump, m.max_correction_radps() / 2);
}

TEST(ReportedMotor, AReportIsCarriedFromItsMeasurementToTheTickEnd) {
  ReportedMotor m(tilt_hex_rotor(), exact(), 500.0);
  std::array<double, 4> speeds{};
  m.tick(600.0, true, ReportedMotor::Report{450.0, 0.004}, kSubstep_s, speeds);
  EXPECT_NEAR(speeds[3], first_order(450.0, 600.0, 0.004, kT_s), 1e-9);
  EXPECT_NEAR(m.speed_radps(), speeds[3], 1e-12);
}

// Seed 000 Sec. VII item 3: thrust halves every 0.1 s, so the speed every 0.2 s.
TEST(ReportedMotor, AFailedOrOfflineEscsRotorCoastsWhateverTheCommand) {
  ReportedMotor m(tilt_hex_rotor(), exact(), 600.0);
  std::array<double, 4> speeds{};
  for (int k = 0; k < 100; ++k) m.tick(600.0, false, std::nullopt, kSubstep_s, speeds);  // 0.2 s
  EXPECT_NEAR(speeds[3], 300.0, 1e-6);
  m.tick(600.0, true, std::nullopt, kSubstep_s, speeds);  // powered again: follows the command
  EXPECT_NEAR(speeds[3], first_order(300.0, 600.0, 4 * kSubstep_s, kT_s), 1e-6);
}
