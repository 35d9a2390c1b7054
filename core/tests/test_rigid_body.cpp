// The equations of motion (seed 000 eqs. 9-10) and their RK4 integration.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "hil/core/allocation.hpp"
#include "hil/core/geometry.hpp"
#include "hil/core/rigid_body.hpp"

using namespace hil::core;

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

Airframe tilt_hex() {
  Airframe af;
  af.mass_kg = 1.8;
  af.J_B_kgm2 = Eigen::Vector3d(1.1549e-2, 1.1368e-2, 1.9444e-2).asDiagonal();
  af.gravity_mps2 = 9.81;
  af.rotors = make_hexarotor({35 * kDeg, 25 * kDeg, 0.0, 0.3726, 0.0, SpinDirection::kCw},
                             {2.50821e-5, 4.80263e-7, 100.53, 691.69, 0.005});
  return af;
}

}  // namespace

TEST(RigidBody, WrenchIsF1uAndF2u) {
  const Airframe af = tilt_hex();
  const std::vector<double> w = {400, 420, 380, 450, 410, 390};
  Eigen::VectorXd u(6);
  for (int i = 0; i < 6; ++i) u[i] = w[i] * w[i];
  const Allocation a = allocation(af.rotors);
  const BodyWrench bw = body_wrench(af, w);
  EXPECT_LT((bw.f_B_N - a.F1 * u).norm(), 1e-12);
  EXPECT_LT((bw.tau_B_Nm - a.F2 * u).norm(), 1e-12);
  // Missing speeds count as zero.
  const BodyWrench partial = body_wrench(af, std::span<const double>(w.data(), 2));
  EXPECT_LT((partial.f_B_N - a.F1.leftCols(2) * u.head(2)).norm(), 1e-12);
}

TEST(RigidBody, FreeFallAndConstantThrustAreExact) {
  Airframe af = tilt_hex();
  RigidBodyState x;
  x.v_W_mps = {1, 0, 0};
  for (int k = 0; k < 100; ++k) x = rk4_step(af, x, BodyWrench{}, 0.01);
  EXPECT_NEAR(x.p_W_m.x(), 1.0, 1e-12);
  EXPECT_NEAR(x.p_W_m.z(), -0.5 * 9.81, 1e-12);
  EXPECT_NEAR(x.v_W_mps.z(), -9.81, 1e-12);
}

// Torque-free axisymmetric top, J = diag(a, a, c): in B, omega_z is constant and
// (omega_x, omega_y) rotates at lambda = (c - a) / a omega_z (Euler's equations). The
// world-frame angular momentum R J omega and the kinetic energy are conserved.
TEST(RigidBody, TorqueFreeSymmetricTopMatchesEuler) {
  Airframe af;
  af.mass_kg = 1.0;
  af.gravity_mps2 = 0.0;
  const double a = 0.02, c = 0.035;
  af.J_B_kgm2 = Eigen::Vector3d(a, a, c).asDiagonal();
  RigidBodyState x;
  x.q_WB = Eigen::Quaterniond(Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 1, 0).normalized()));
  x.omega_B_radps = {1.5, 0.0, 4.0};
  const Eigen::Vector3d L0 = x.q_WB * (af.J_B_kgm2 * x.omega_B_radps);
  const double E0 = 0.5 * x.omega_B_radps.dot(af.J_B_kgm2 * x.omega_B_radps);
  const double dt = 1e-3;
  for (int k = 0; k < 2000; ++k) x = rk4_step(af, x, BodyWrench{}, dt);
  const double lambda = (c - a) / a * 4.0, t = 2.0;
  EXPECT_NEAR(x.omega_B_radps.x(), 1.5 * std::cos(lambda * t), 1e-9);
  EXPECT_NEAR(x.omega_B_radps.y(), 1.5 * std::sin(lambda * t), 1e-9);
  EXPECT_NEAR(x.omega_B_radps.z(), 4.0, 1e-12);
  EXPECT_LT((x.q_WB * (af.J_B_kgm2 * x.omega_B_radps) - L0).norm(), 1e-10);
  EXPECT_NEAR(0.5 * x.omega_B_radps.dot(af.J_B_kgm2 * x.omega_B_radps), E0, 1e-10);
  EXPECT_NEAR(x.q_WB.norm(), 1.0, 1e-15);
}

TEST(RigidBody, HoverInputIsAnEquilibrium) {
  // A flat quadrotor at equal speeds: F1 u = W e3, F2 u = 0.
  Airframe af;
  af.mass_kg = 2.0;
  af.gravity_mps2 = 9.81;
  af.J_B_kgm2 = Eigen::Vector3d(0.02, 0.02, 0.04).asDiagonal();
  af.rotors = make_tilted_multirotor({4, 0.0, 0.0, 0.0, 0.3, SpinDirection::kCcw}, {1e-5, 2e-7, 0.0, 1000.0, 0.005});
  const double w = std::sqrt(af.weight_N() / (4 * 1e-5));
  const std::vector<double> speeds(4, w);
  const RigidBodyDerivative d = rigid_body_derivative(af, RigidBodyState{}, body_wrench(af, speeds));
  EXPECT_LT(d.v_dot_W_mps2.norm(), 1e-12);
  EXPECT_LT(d.omega_dot_B_radps2.norm(), 1e-12);
}

// Fourth order: halving the step divides the error by ~16 (reference: a tiny step).
TEST(RigidBody, Rk4IsFourthOrder) {
  const Airframe af = tilt_hex();
  const std::vector<double> w = {400, 430, 380, 450, 410, 390};
  RigidBodyState x0;
  x0.omega_B_radps = {0.5, -0.3, 0.8};
  auto run = [&](double dt) {
    RigidBodyState x = x0;
    const int n = static_cast<int>(std::lround(1.0 / dt));
    for (int k = 0; k < n; ++k) x = rk4_step(af, x, w, dt);
    return x;
  };
  const RigidBodyState ref = run(1e-4);
  const double e1 = (run(0.02).p_W_m - ref.p_W_m).norm();
  const double e2 = (run(0.01).p_W_m - ref.p_W_m).norm();
  EXPECT_GT(e1 / e2, 12.0);
  EXPECT_LT(e1 / e2, 20.0);
  const double r1 = attitude_error_rad(run(0.02).q_WB, ref.q_WB);
  const double r2 = attitude_error_rad(run(0.01).q_WB, ref.q_WB);
  EXPECT_GT(r1 / r2, 12.0);
}

TEST(RigidBody, AttitudeErrorIsTheRotationAngle) {
  const Eigen::Quaterniond a(Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitX()));
  const Eigen::Quaterniond b = a * Eigen::Quaterniond(Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitY()));
  EXPECT_NEAR(attitude_error_rad(a, b), 0.05, 1e-14);
  EXPECT_NEAR(attitude_error_rad(a, Eigen::Quaterniond(-a.coeffs())), 0.0, 1e-14);  // q ~ -q
}
