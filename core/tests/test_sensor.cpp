// StateSensor: seed 000 Sec. VII feedback (100 Hz, 12 ms late, Table III noise).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "hil/core/sensor.hpp"

using namespace hil::core;

namespace {

constexpr std::int64_t kMs = 1'000'000;

// A smooth truth trajectory, distinct in every component.
RigidBodyState truth(std::int64_t t_ns) {
  const double t = 1e-9 * static_cast<double>(t_ns);
  RigidBodyState s;
  s.p_W_m = {t, 2 * t, std::sin(t)};
  s.v_W_mps = {1, 2, std::cos(t)};
  s.q_WB = Eigen::Quaterniond(Eigen::AngleAxisd(0.3 * t, Eigen::Vector3d(1, 2, 3).normalized()));
  s.omega_B_radps = {0.1 * t, -0.2, 0.3};
  return s;
}

StateSensorConfig perfect() {
  StateSensorConfig c;
  c.noise_scale = 0.0;
  return c;
}

}  // namespace

TEST(StateSensor, Samples100HzAndDelivers12msLate) {
  StateSensor sensor(perfect());
  EXPECT_EQ(sensor.period_ns(), 10 * kMs);
  std::vector<Measurement> got;
  std::int64_t first_delivery_seen = -1;
  for (std::int64_t t = 0; t <= 1000 * kMs; t += kMs / 2) {  // 2 kHz physics
    sensor.sample(t, truth(t));
    const auto m = sensor.latest(t);
    if (!m) {
      EXPECT_LT(t, 12 * kMs);
      continue;
    }
    if (first_delivery_seen < 0) first_delivery_seen = t;
    if (got.empty() || got.back().sequence != m->sequence) {
      got.push_back(*m);
      EXPECT_EQ(t, m->delivery_time_ns);  // seen at the first step at its delivery time
    }
  }
  EXPECT_EQ(first_delivery_seen, 12 * kMs);
  ASSERT_EQ(got.size(), 99u);  // samples at 0, 10, ..., 980 ms delivered by 1 s
  for (std::size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i].sequence, i);
    EXPECT_EQ(got[i].sample_time_ns, static_cast<std::int64_t>(i) * 10 * kMs);
    EXPECT_EQ(got[i].delivery_time_ns - got[i].sample_time_ns, 12 * kMs);
  }
}

TEST(StateSensor, NoiseFreeMeasurementIsTheTruthAtTheSampleTime) {
  StateSensor sensor(perfect());
  for (std::int64_t t = 0; t <= 200 * kMs; t += 2 * kMs) {  // 500 Hz control loop
    sensor.sample(t, truth(t));
    const auto m = sensor.latest(t);
    if (!m) continue;
    const RigidBodyState x = truth(m->sample_time_ns);
    EXPECT_EQ(m->state.p_W_m, x.p_W_m);
    EXPECT_EQ(m->state.v_W_mps, x.v_W_mps);
    EXPECT_EQ(m->state.q_WB.coeffs(), x.q_WB.coeffs());
    EXPECT_EQ(m->state.omega_B_radps, x.omega_B_radps);
    EXPECT_EQ(m->sample_time_ns % (10 * kMs), 0);
    EXPECT_LE(t - m->sample_time_ns, 22 * kMs);  // at most delay + one period old
  }
}

TEST(StateSensor, NoiseMatchesTableIII) {
  StateSensorConfig cfg;  // Table III, scale 1
  cfg.seed = 3;
  StateSensor sensor(cfg);
  const RigidBodyState x = truth(0);
  const int n = 20000;
  Eigen::Vector4d sum2 = Eigen::Vector4d::Zero();  // p, v, R, omega
  Eigen::Vector4d sum = Eigen::Vector4d::Zero();
  for (int k = 0; k < n; ++k) {
    const std::int64_t t = k * 10 * kMs;
    sensor.sample(t, x);
    const auto m = sensor.latest(t + 12 * kMs);
    ASSERT_TRUE(m);
    ASSERT_EQ(m->sequence, static_cast<std::uint64_t>(k));
    // R_meas = R exp([n]x)  =>  n = log(R^T R_meas)
    const Eigen::AngleAxisd aa(x.q_WB.conjugate() * m->state.q_WB);
    const Eigen::Vector3d e[4] = {m->state.p_W_m - x.p_W_m, m->state.v_W_mps - x.v_W_mps, aa.angle() * aa.axis(),
                                  m->state.omega_B_radps - x.omega_B_radps};
    for (int j = 0; j < 4; ++j) {
      sum[j] += e[j].sum();
      sum2[j] += e[j].squaredNorm();
    }
  }
  const double expected[4] = {6.4e-4, 1.4e-3, 1.2e-3, 2.7e-3};
  for (int j = 0; j < 4; ++j) {
    const double std = std::sqrt(sum2[j] / (3.0 * n));
    EXPECT_NEAR(std, expected[j], 0.02 * expected[j]) << j;
    EXPECT_NEAR(sum[j] / (3.0 * n), 0.0, 0.02 * expected[j]) << j;
  }
}

TEST(StateSensor, NoiseScaleAndSeed) {
  auto first = [](double scale, std::uint64_t seed) -> Eigen::Vector3d {
    StateSensorConfig c;
    c.noise_scale = scale;
    c.seed = seed;
    StateSensor s(c);
    s.sample(0, truth(0));
    return s.latest(12 * kMs)->state.p_W_m - truth(0).p_W_m;
  };
  EXPECT_TRUE(first(2.0, 5).isApprox(2.0 * first(1.0, 5), 1e-12));
  EXPECT_EQ(first(1.0, 5), first(1.0, 5));
  EXPECT_NE(first(1.0, 5), first(1.0, 6));
  EXPECT_EQ(first(0.0, 5), Eigen::Vector3d::Zero());
}

TEST(StateSensor, DropoutAndExtraDelay) {
  StateSensor sensor(perfect());
  sensor.sample(0, truth(0));
  sensor.set_dropout(true);
  sensor.sample(10 * kMs, truth(10 * kMs));  // lost
  sensor.set_dropout(false);
  EXPECT_EQ(sensor.latest(12 * kMs)->sample_time_ns, 0);  // in flight before the dropout
  sensor.set_extra_delay_ns(30 * kMs);
  sensor.sample(20 * kMs, truth(20 * kMs));
  EXPECT_EQ(sensor.latest(61 * kMs)->sample_time_ns, 0);
  const auto m = sensor.latest(62 * kMs);
  EXPECT_EQ(m->sample_time_ns, 20 * kMs);
  EXPECT_EQ(m->delivery_time_ns, 62 * kMs);
  EXPECT_EQ(m->sequence, 1u);
  // Lowering the delay again never delivers out of order.
  sensor.set_extra_delay_ns(0);
  sensor.sample(30 * kMs, truth(30 * kMs));
  EXPECT_EQ(sensor.latest(100 * kMs)->delivery_time_ns, 62 * kMs);  // FIFO: not before 62 ms
  EXPECT_EQ(sensor.latest(100 * kMs)->sample_time_ns, 30 * kMs);
  EXPECT_EQ(sensor.overflows(), 0u);
}
