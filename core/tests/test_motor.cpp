// MotorModel: the ESC + motor + propeller of seed 000 Sec. VII.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "hil/core/motor.hpp"
#include "tilt_hex_rotor.hpp"

using namespace hil::core;

namespace {

// A Tilt-Hex rotor (airframes/tilt-hex.yaml).
using hil::core::testing::tilt_hex_rotor;

MotorConfig no_quantisation() {
  MotorConfig c;
  c.quantization_bits = 0;
  return c;
}

}  // namespace

TEST(Motor, FirstOrderStepResponseHasTheRotorTimeConstant) {
  MotorModel m(tilt_hex_rotor(), no_quantisation());
  m.command(600.0);
  for (int k = 0; k < 50; ++k) m.step(1e-4);  // 5 ms = T
  EXPECT_NEAR(m.state().speed_radps, 600.0 * (1.0 - std::exp(-1.0)), 1e-9);
  // Exact discretisation: the step size does not matter.
  MotorModel one(tilt_hex_rotor(), no_quantisation());
  one.command(600.0);
  one.step(0.005);
  EXPECT_NEAR(one.state().speed_radps, m.state().speed_radps, 1e-9);
  for (int k = 0; k < 100; ++k) m.step(1e-3);
  EXPECT_NEAR(m.state().speed_radps, 600.0, 1e-6);
  EXPECT_EQ(m.output_speed_radps(), m.state().speed_radps);  // no RNG: no noise
}

TEST(Motor, CommandIsClampedAndZeroStops) {
  MotorModel m(tilt_hex_rotor(), no_quantisation());
  m.command(1.0);
  EXPECT_EQ(m.state().setpoint_radps, 100.53);  // below w_min: w_min
  m.command(1e4);
  EXPECT_EQ(m.state().setpoint_radps, 691.69);  // above w_max: w_max
  m.command(0.0);
  EXPECT_EQ(m.state().setpoint_radps, 0.0);  // exactly 0: stop, not w_min
  m.reset(500.0);
  m.command(0.0);
  for (int k = 0; k < 200; ++k) m.step(1e-3);
  EXPECT_LT(m.state().speed_radps, 500.0 * std::exp(-40.0) * 1.001);
  EXPECT_EQ(m.state().invalid_commands, 0u);
}

TEST(Motor, InvalidCommandsAreCountedAndStop) {
  MotorModel m(tilt_hex_rotor());
  m.command(300.0);
  m.command(std::nan(""));
  EXPECT_EQ(m.state().setpoint_radps, 0.0);
  m.command(-5.0);
  m.command(std::numeric_limits<double>::infinity());
  EXPECT_EQ(m.state().setpoint_radps, 0.0);
  EXPECT_EQ(m.state().invalid_commands, 3u);
}

TEST(Motor, TenBitQuantisationStepIsMaxOver1023) {
  MotorModel m(tilt_hex_rotor());  // default: 10 bit
  const double q = 691.69 / 1023.0;
  EXPECT_DOUBLE_EQ(m.quantization_step_radps(), q);
  // 0.108 Hz, the "approx. 0.12 Hz" of seed 000 Sec. VII for this rotor's range.
  EXPECT_NEAR(q / (2 * std::numbers::pi), 0.1076, 1e-4);
  for (int k = 149; k <= 1023; k += 37) {
    EXPECT_NEAR(m.setpoint_for(k * q + 0.4 * q), k * q, 1e-9) << k;
    EXPECT_NEAR(m.setpoint_for(k * q - 0.4 * q), k * q, 1e-9) << k;
  }
  EXPECT_NEAR(m.setpoint_for(691.69), 1023 * q, 1e-9);
  // The lowest level at or above w_min (100.53 / q = 148.67 -> level 149).
  EXPECT_NEAR(m.setpoint_for(100.53), 149 * q, 1e-9);
  EXPECT_GE(m.setpoint_for(100.6), 100.53);
  // Configurable resolution.
  MotorConfig c8;
  c8.quantization_bits = 8;
  EXPECT_DOUBLE_EQ(MotorModel(tilt_hex_rotor(), c8).quantization_step_radps(), 691.69 / 255.0);
}

TEST(Motor, FailedRotorThrustHalvesEvery100ms) {
  MotorModel m(tilt_hex_rotor());
  m.reset(600.0);
  m.command(600.0);
  m.fail();
  m.command(691.69);  // ignored while failed
  EXPECT_EQ(m.state().mode, MotorMode::kFailed);
  for (int k = 0; k < 100; ++k) m.step(1e-3);
  const double w1 = m.state().speed_radps;
  // Thrust ~ u = w^2 halves in t_1/2 = 0.1 s; the speed then is w0 / sqrt(2).
  EXPECT_NEAR(w1 * w1, 0.5 * 600.0 * 600.0, 1e-6);
  for (int k = 0; k < 100; ++k) m.step(1e-3);
  EXPECT_NEAR(m.state().speed_radps, 300.0, 1e-9);  // speed halves every 0.2 s
  m.restore();
  m.command(600.0);
  for (int k = 0; k < 100; ++k) m.step(1e-3);
  EXPECT_NEAR(m.state().speed_radps, m.setpoint_for(600.0), 1e-6);
}

TEST(Motor, DegradeScalesThrustAndStuckFreezes) {
  MotorModel m(tilt_hex_rotor(), no_quantisation());
  m.reset(400.0);
  m.command(400.0);
  m.degrade(0.5);
  m.step(1e-3);
  const double w_eff = m.effective_speed_radps();
  EXPECT_NEAR(w_eff * w_eff, 0.5 * 400.0 * 400.0, 1e-9);  // u_eff = 0.5 u
  m.degrade(7.0);
  EXPECT_EQ(m.state().thrust_efficiency, 1.0);  // clamped
  m.stuck();
  m.command(650.0);
  for (int k = 0; k < 100; ++k) m.step(1e-3);
  EXPECT_EQ(m.state().speed_radps, 400.0);
  EXPECT_EQ(m.state().mode, MotorMode::kStuck);
  m.degrade(0.3);
  m.restore();
  EXPECT_EQ(m.state().thrust_efficiency, 1.0);
  m.command(650.0);
  for (int k = 0; k < 100; ++k) m.step(1e-3);
  EXPECT_NEAR(m.state().speed_radps, 650.0, 1e-6);
}

TEST(Motor, NoiseStdGrowsLinearlyWithSpeed) {
  MotorModel m(tilt_hex_rotor());
  std::mt19937_64 rng(42);
  const double w = m.setpoint_for(0.5 * 691.69);
  m.reset(w);
  m.command(w);
  const int n = 200000;
  double sum = 0.0, sum2 = 0.0;
  for (int k = 0; k < n; ++k) {
    m.step(1e-3, &rng);
    const double e = m.output_speed_radps() - m.state().speed_radps;
    sum += e;
    sum2 += e * e;
  }
  const double mean = sum / n;
  const double std = std::sqrt(sum2 / n - mean * mean);
  const double expected = 2 * std::numbers::pi * 0.32 * w / 691.69;  // Table III, linear in w
  EXPECT_NEAR(std, expected, 0.02 * expected);
  EXPECT_NEAR(mean, 0.0, 0.02 * expected);
  EXPECT_EQ(m.state().speed_radps, w);  // noise is on the output only
  // At rest there is no noise.
  m.reset(0.0);
  m.step(1e-3, &rng);
  EXPECT_EQ(m.output_speed_radps(), 0.0);
}

TEST(Motor, NoiseIsReproducibleFromTheSeed) {
  auto run = [](std::uint64_t seed) {
    MotorModel m(tilt_hex_rotor());
    std::mt19937_64 rng(seed);
    m.reset(500.0);
    m.command(500.0);
    double acc = 0.0;
    for (int k = 0; k < 1000; ++k) {
      m.step(1e-3, &rng);
      acc += m.output_speed_radps() * (k + 1);
    }
    return acc;
  };
  EXPECT_EQ(run(7), run(7));
  EXPECT_NE(run(7), run(8));
}
