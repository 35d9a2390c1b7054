// Validation of the Bullet plant against the independent RK4 integration of seed 000
// eqs. 9-10 (hil::core::rk4_step), plus determinism, ground contact and hover equilibrium.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <iostream>
#include <numbers>
#include <vector>

#include "hil/core/analysis.hpp"
#include "hil/core/geometry.hpp"
#include "hil/core/rigid_body.hpp"
#include "hil/plant/bullet_plant.hpp"

using namespace hil;
using core::Airframe;
using core::RigidBodyState;

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// Tilt-Hex, as airframes/tilt-hex.yaml (seed 000 Sec. VI-A, inertia of seed 003 Table I).
Airframe tilt_hex() {
  Airframe af;
  af.name = "tilt-hex";
  af.mass_kg = 1.8;
  af.J_B_kgm2 = Eigen::Vector3d(1.1549e-2, 1.1368e-2, 1.9444e-2).asDiagonal();
  af.gravity_mps2 = 9.81;
  const core::Propulsion prop{2.50821e-5, 4.80263e-7, 100.53, 691.69, 0.005};
  af.rotors = core::make_hexarotor({35 * kDeg, 25 * kDeg, 0.0, 0.3726, 0.0, core::SpinDirection::kCw}, prop);
  return af;
}

// Thesis tilted quadrotor, as airframes/tilted-quad.yaml (orelli2025 Table 7.1).
Airframe tilted_quad() {
  Airframe af;
  af.name = "tilted-quad";
  af.mass_kg = 3.0;
  af.J_B_kgm2 = Eigen::Vector3d(0.050, 0.052, 0.080).asDiagonal();
  af.gravity_mps2 = 9.81;
  const core::Propulsion prop{0.01, 0.002, 0.0, 38.730, 0.005};
  af.rotors = core::make_tilted_multirotor({4, 0.0, 35 * kDeg, 25 * kDeg, 0.525, core::SpinDirection::kCcw}, prop);
  return af;
}

// The tilt-hex with a full (non-diagonal) inertia: the principal frame is not B.
Airframe tilt_hex_full_inertia() {
  Airframe af = tilt_hex();
  const Eigen::Matrix3d R = Eigen::AngleAxisd(25 * kDeg, Eigen::Vector3d(1, 2, 0.5).normalized()).toRotationMatrix();
  af.J_B_kgm2 = R * Eigen::Vector3d(1.0e-2, 1.3e-2, 2.1e-2).asDiagonal() * R.transpose();
  af.name = "tilt-hex-full-J";
  return af;
}

struct Hover {
  Eigen::VectorXd speed_radps;
  Eigen::Quaterniond q_WB;  // attitude with the hover force F1 u along +z_W
};

// Hover input of the analysis (F1 u = W d*, F2 u = 0), polished by one least-squares
// correction of F u = [W d*; 0] so that the LP tolerance does not show up as a drift.
Hover hover(const Airframe& af) {
  const core::AirframeAnalysis r = core::analyze_airframe(af, {}, false);
  EXPECT_TRUE(r.hover_input.defined);
  const core::Allocation a = core::allocation(af.rotors);
  const Eigen::MatrixXd F = a.F();
  Eigen::VectorXd u = r.hover_input.u;
  Eigen::Matrix<double, 6, 1> target;
  target << af.weight_N() * r.hover.d_star_B, Eigen::Vector3d::Zero();
  u += F.completeOrthogonalDecomposition().solve(target - F * u);
  Hover h;
  h.speed_radps = u.cwiseSqrt();
  h.q_WB = Eigen::Quaterniond::FromTwoVectors(a.F1 * u, Eigen::Vector3d::UnitZ());
  return h;
}

// A time-varying manoeuvre around hover: w_i(t) = w_hover_i (1 + A sin(2 pi f_i t)), starting
// exactly at hover. Different frequencies per rotor make the body translate and rotate.
std::vector<double> manoeuvre(const Hover& h, double t_s, double amplitude) {
  std::vector<double> w(h.speed_radps.size());
  for (std::size_t i = 0; i < w.size(); ++i) {
    const double f_hz = 0.4 + 0.15 * static_cast<double>(i);
    w[i] = h.speed_radps[i] * (1.0 + amplitude * std::sin(2 * std::numbers::pi * f_hz * t_s));
  }
  return w;
}

struct Comparison {
  double max_position_error_m = 0.0;
  double max_attitude_error_rad = 0.0;
  double max_velocity_error_mps = 0.0;
  double max_omega_error_radps = 0.0;
  double final_position_error_m = 0.0;
  double final_attitude_error_rad = 0.0;
  double max_tilt_rad = 0.0;      // largest angle between z_B and z_W
  double max_rotation_rad = 0.0;  // largest rotation from the initial attitude
  double max_displacement_m = 0.0;
};

// Bullet at its default 2 kHz vs RK4 at 0.1 ms, both with the same inputs held for 2 ms
// (500 Hz control), compared every control step over duration_s.
Comparison compare(const Airframe& af, double amplitude, double duration_s) {
  const Hover h = hover(af);
  RigidBodyState x0;
  x0.p_W_m = Eigen::Vector3d(0, 0, 100.0);  // far above the ground
  x0.q_WB = h.q_WB;
  plant::BulletPlantConfig cfg;
  cfg.initial_state = x0;
  plant::BulletPlant bullet(af, cfg);

  const int kControlSteps = static_cast<int>(std::lround(duration_s / 0.002));
  const int kRk4PerControl = 20;  // 0.1 ms
  RigidBodyState ref = x0;
  Comparison c;
  for (int k = 0; k < kControlSteps; ++k) {
    const std::vector<double> w = manoeuvre(h, 0.002 * k, amplitude);
    bullet.set_rotor_speeds(w);
    bullet.step(0.002);
    const core::BodyWrench wrench = core::body_wrench(af, w);
    for (int j = 0; j < kRk4PerControl; ++j) ref = core::rk4_step(af, ref, wrench, 0.002 / kRk4PerControl);

    const RigidBodyState b = bullet.state();
    const double ep = (b.p_W_m - ref.p_W_m).norm();
    const double eR = core::attitude_error_rad(b.q_WB, ref.q_WB);
    c.max_position_error_m = std::max(c.max_position_error_m, ep);
    c.max_attitude_error_rad = std::max(c.max_attitude_error_rad, eR);
    c.max_velocity_error_mps = std::max(c.max_velocity_error_mps, (b.v_W_mps - ref.v_W_mps).norm());
    c.max_omega_error_radps = std::max(c.max_omega_error_radps, (b.omega_B_radps - ref.omega_B_radps).norm());
    c.final_position_error_m = ep;
    c.final_attitude_error_rad = eR;
    const Eigen::Vector3d z_B_W = ref.q_WB * Eigen::Vector3d::UnitZ();
    c.max_tilt_rad = std::max(c.max_tilt_rad, std::acos(std::clamp(z_B_W.z(), -1.0, 1.0)));
    c.max_rotation_rad = std::max(c.max_rotation_rad, core::attitude_error_rad(ref.q_WB, x0.q_WB));
    c.max_displacement_m = std::max(c.max_displacement_m, (ref.p_W_m - x0.p_W_m).norm());
  }
  EXPECT_EQ(bullet.time_ns(), static_cast<std::int64_t>(kControlSteps) * 2'000'000);
  return c;
}

void report(const std::string& name, const Comparison& c) {
  std::cout << "[ " << name << " ] Bullet 2 kHz vs RK4 0.1 ms over 5 s:"
            << " max |dp| = " << c.max_position_error_m * 1e3 << " mm"
            << ", max dR = " << c.max_attitude_error_rad * 1e3 << " mrad"
            << ", max |dv| = " << c.max_velocity_error_mps * 1e3 << " mm/s"
            << ", max |dw| = " << c.max_omega_error_radps * 1e3 << " mrad/s"
            << ", final |dp| = " << c.final_position_error_m * 1e3 << " mm"
            << ", final dR = " << c.final_attitude_error_rad * 1e3 << " mrad"
            << " | manoeuvre: max rotation " << c.max_rotation_rad / kDeg << " deg, max tilt " << c.max_tilt_rad / kDeg
            << " deg, max displacement " << c.max_displacement_m << " m\n";
  ::testing::Test::RecordProperty(name + "_max_position_error_m", std::to_string(c.max_position_error_m));
  ::testing::Test::RecordProperty(name + "_max_attitude_error_rad", std::to_string(c.max_attitude_error_rad));
}

void expect_valid(const Comparison& c) {
  EXPECT_LT(c.max_position_error_m, 1e-3);
  EXPECT_LT(c.max_attitude_error_rad, 1e-3);
  // The manoeuvre is not trivial: tens of degrees of rotation and real translation.
  EXPECT_GT(c.max_rotation_rad, 20 * kDeg);
  EXPECT_GT(c.max_displacement_m, 0.5);
}

}  // namespace

TEST(BulletPlant, MatchesRk4TiltHex) {
  const Comparison c = compare(tilt_hex(), 0.005, 5.0);
  report("tilt-hex", c);
  expect_valid(c);
}

TEST(BulletPlant, MatchesRk4TiltHexWithFullInertia) {
  const Airframe af = tilt_hex_full_inertia();
  const Comparison c = compare(af, 0.005, 5.0);
  report("tilt-hex-full-J", c);
  expect_valid(c);
}

TEST(BulletPlant, MatchesRk4TiltedQuad) {
  const Comparison c = compare(tilted_quad(), 0.01, 5.0);
  report("tilted-quad", c);
  expect_valid(c);
}

// Leapfrog is exact for a constant acceleration: free fall from rest, and a constant thrust.
TEST(BulletPlant, FreeFallIsExact) {
  plant::BulletPlantConfig cfg;
  cfg.initial_state.p_W_m = {0, 0, 100};
  cfg.initial_state.v_W_mps = {1, 0, 2};
  plant::BulletPlant p(tilt_hex(), cfg);
  p.step(2.0);
  const RigidBodyState s = p.state();
  const double g = 9.81;
  EXPECT_NEAR(s.p_W_m.x(), 2.0, 1e-10);  // rounding over 4000 substeps
  EXPECT_NEAR(s.p_W_m.z(), 100.0 + 2.0 * 2.0 - 0.5 * g * 4.0, 1e-10);
  EXPECT_NEAR(s.v_W_mps.z(), 2.0 - g * 2.0, 1e-10);
  EXPECT_NEAR(s.v_W_mps.x(), 1.0, 1e-10);
}

TEST(BulletPlant, PrincipalFrame) {
  plant::BulletPlant diag(tilt_hex());
  EXPECT_TRUE(diag.R_BP().isIdentity(0.0));
  const Airframe af = tilt_hex_full_inertia();
  plant::BulletPlant full(af);
  const Eigen::Matrix3d& R = full.R_BP();
  EXPECT_NEAR(R.determinant(), 1.0, 1e-12);
  const Eigen::Matrix3d J_P = R.transpose() * af.J_B_kgm2 * R;
  EXPECT_LT((J_P - Eigen::Matrix3d(J_P.diagonal().asDiagonal())).norm(), 1e-15);
  // The state round-trips through Bullet's principal frame.
  RigidBodyState s;
  s.p_W_m = {1, 2, 30};
  s.v_W_mps = {0.1, -0.2, 0.3};
  s.q_WB = Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, -1, 2).normalized()));
  s.omega_B_radps = {0.4, -0.5, 0.6};
  full.reset(s);
  const RigidBodyState t = full.state();
  EXPECT_LT((t.p_W_m - s.p_W_m).norm(), 1e-14);
  EXPECT_LT((t.v_W_mps - s.v_W_mps).norm(), 1e-14);
  EXPECT_LT(core::attitude_error_rad(t.q_WB, s.q_WB), 1e-12);
  EXPECT_LT((t.omega_B_radps - s.omega_B_radps).norm(), 1e-12);
}

TEST(BulletPlant, Deterministic) {
  const Airframe af = tilt_hex_full_inertia();
  const Hover h = hover(af);
  auto run = [&] {
    plant::BulletPlantConfig cfg;
    cfg.initial_state.p_W_m = {0, 0, 50};
    cfg.initial_state.q_WB = h.q_WB;
    plant::BulletPlant p(af, cfg);
    std::vector<double> trace;
    for (int k = 0; k < 1000; ++k) {
      p.set_rotor_speeds(manoeuvre(h, 0.002 * k, 0.05));
      p.step(0.002);
      const RigidBodyState s = p.state();
      trace.insert(trace.end(), s.p_W_m.data(), s.p_W_m.data() + 3);
      trace.insert(trace.end(), s.v_W_mps.data(), s.v_W_mps.data() + 3);
      trace.insert(trace.end(), s.q_WB.coeffs().data(), s.q_WB.coeffs().data() + 4);
      trace.insert(trace.end(), s.omega_B_radps.data(), s.omega_B_radps.data() + 3);
    }
    return trace;
  };
  const std::vector<double> a = run();
  const std::vector<double> b = run();
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(double)), 0);
}

TEST(BulletPlant, ZeroThrustComesToRestOnTheGround) {
  plant::BulletPlantConfig cfg;
  cfg.ground_height_m = 0.5;
  cfg.initial_state.p_W_m = {0.2, -0.3, 1.5};  // 1 m above the ground
  plant::BulletPlant p(tilt_hex(), cfg);
  p.set_rotor_speeds(std::vector<double>(6, 0.0));
  EXPECT_FALSE(p.on_ground());
  p.step(0.3);
  EXPECT_FALSE(p.on_ground());  // still falling: 1 m takes 0.45 s
  p.step(2.7);
  const RigidBodyState s = p.state();
  // Resting level: the hub box (half height 0.05) and the rotor guards (radius 0.05 at z = 0).
  const double rest_z = cfg.ground_height_m + cfg.hub_half_extents_B_m.z();
  std::cout << "[ ground ] after 3 s: z - rest = " << (s.p_W_m.z() - rest_z) * 1e3 << " mm, |v| = " << s.v_W_mps.norm()
            << " m/s, |w| = " << s.omega_B_radps.norm() << " rad/s\n";
  EXPECT_TRUE(p.on_ground());
  EXPECT_NEAR(s.p_W_m.z(), rest_z, 2e-3);
  EXPECT_LT(s.v_W_mps.norm(), 1e-3);
  EXPECT_LT(s.omega_B_radps.norm(), 1e-3);
  EXPECT_LT(core::attitude_error_rad(s.q_WB, Eigen::Quaterniond::Identity()), 1e-3);
  EXPECT_LT((s.p_W_m.head<2>() - Eigen::Vector2d(0.2, -0.3)).norm(), 1e-3);  // no sliding
}

// Contact -> flight: a flat quadrotor resting on the ground takes off with 1.2 x its weight.
TEST(BulletPlant, TakesOffFromTheGround) {
  Airframe af = tilted_quad();
  const core::Propulsion prop{0.01, 0.002, 0.0, 38.730, 0.005};
  af.rotors = core::make_tilted_multirotor({4, 0.0, 0.0, 0.0, 0.525, core::SpinDirection::kCcw}, prop);
  plant::BulletPlantConfig cfg;
  cfg.initial_state.p_W_m = {0, 0, cfg.hub_half_extents_B_m.z()};
  plant::BulletPlant p(af, cfg);
  p.step(0.2);
  ASSERT_TRUE(p.on_ground());
  const RigidBodyState rest = p.state();
  EXPECT_LT(core::attitude_error_rad(rest.q_WB, Eigen::Quaterniond::Identity()), 1e-9);
  const double z0 = rest.p_W_m.z();
  const double w = std::sqrt(1.2 * af.weight_N() / (4 * 0.01));
  p.set_rotor_speeds(std::vector<double>(4, w));
  p.step(1.0);
  EXPECT_FALSE(p.on_ground());
  const RigidBodyState s = p.state();
  const double a = 0.2 * af.gravity_mps2;
  EXPECT_NEAR(s.p_W_m.z() - z0, 0.5 * a, 1e-3);
  EXPECT_NEAR(s.v_W_mps.z(), a, 1e-3);
  // Bullet's sequential contact solver releases the contacts not quite symmetrically.
  std::cout << "[ take-off ] after 1 s: dz error " << (s.p_W_m.z() - z0 - 0.5 * a) * 1e3 << " mm, lateral "
            << s.p_W_m.head<2>().norm() * 1e3 << " mm, tilt "
            << core::attitude_error_rad(s.q_WB, Eigen::Quaterniond::Identity()) * 1e3 << " mrad\n";
  EXPECT_LT(s.p_W_m.head<2>().norm(), 1e-3);
  EXPECT_LT(core::attitude_error_rad(s.q_WB, Eigen::Quaterniond::Identity()), 1e-3);
}

TEST(BulletPlant, HoverEquilibriumOfTiltHex) {
  const Airframe af = tilt_hex();
  const Hover h = hover(af);
  // The hover speeds of the analysis itself (no polishing) keep the vehicle still too.
  const core::AirframeAnalysis r = core::analyze_airframe(af, {}, false);
  for (const Eigen::VectorXd& speeds : {h.speed_radps, r.hover_input.speed_radps}) {
    plant::BulletPlantConfig cfg;
    cfg.initial_state.p_W_m = {0, 0, 10};
    cfg.initial_state.q_WB = h.q_WB;
    plant::BulletPlant p(af, cfg);
    p.set_rotor_speeds(std::span<const double>(speeds.data(), speeds.size()));
    p.step(1.0);
    const RigidBodyState s = p.state();
    const double drift = (s.p_W_m - cfg.initial_state.p_W_m).norm();
    std::cout << "[ hover ] drift over 1 s = " << drift << " m, rotation = " << core::attitude_error_rad(s.q_WB, h.q_WB)
              << " rad\n";
    EXPECT_LT(drift, 1e-6);
    EXPECT_FALSE(p.on_ground());
  }
}

TEST(BulletPlant, SubstepsStayOnTheGrid) {
  plant::BulletPlant p(tilt_hex());  // 2 kHz: 0.5 ms substeps
  EXPECT_EQ(p.substep_ns(), 500'000);
  p.step(0.002);
  EXPECT_EQ(p.substeps(), 4);
  p.step(0.0003);
  EXPECT_EQ(p.substeps(), 4);  // 0.3 ms kept for later
  p.step(0.0003);
  EXPECT_EQ(p.substeps(), 5);
  EXPECT_EQ(p.time_ns(), 2'500'000);
}

TEST(BulletPlant, BadInputsAreCountedNotThrown) {
  plant::BulletPlant p(tilt_hex());
  const double bad[] = {1.0, std::nan(""), -3.0};
  p.set_rotor_speeds(bad);  // wrong size, NaN, negative
  EXPECT_EQ(p.invalid_inputs(), 3u);
  EXPECT_EQ(p.rotor_speeds_radps()[1], 0.0);
  EXPECT_EQ(p.rotor_speeds_radps()[5], 0.0);
}

TEST(BulletPlant, RejectsBadConfig) {
  plant::BulletPlantConfig cfg;
  cfg.physics_rate_hz = 500.0;
  try {
    plant::BulletPlant p(tilt_hex(), cfg);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("physics_rate_hz = 500"), std::string::npos) << e.what();
  }
  Airframe af = tilt_hex();
  af.mass_kg = 0.0;
  EXPECT_THROW(plant::BulletPlant(af, {}), std::invalid_argument);
}

TEST(BulletPlant, CostPerStep) {
  const Airframe af = tilt_hex();
  const Hover h = hover(af);
  plant::BulletPlantConfig cfg;
  cfg.initial_state.p_W_m = {0, 0, 100};
  cfg.initial_state.q_WB = h.q_WB;
  plant::BulletPlant p(af, cfg);
  const int kSteps = 20000;  // 0.5 ms substeps: 10 s
  const auto t0 = std::chrono::steady_clock::now();
  for (int k = 0; k < kSteps; ++k) {
    if (k % 4 == 0) p.set_rotor_speeds(manoeuvre(h, 0.0005 * k, 0.02));
    p.step_ns(500'000);
  }
  const double us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
  std::cout << "[ cost ] " << us / kSteps << " us per 0.5 ms physics substep (airborne)\n";
  RecordProperty("us_per_substep", std::to_string(us / kSteps));
  // Resting on the ground (contacts active).
  plant::BulletPlantConfig g;
  g.initial_state.p_W_m = {0, 0, 0.05};
  plant::BulletPlant q(af, g);
  q.step(0.5);
  const auto t1 = std::chrono::steady_clock::now();
  for (int k = 0; k < kSteps; ++k) q.step_ns(500'000);
  const double us_g = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t1).count();
  std::cout << "[ cost ] " << us_g / kSteps << " us per substep (resting, 5 contacts)\n";
  EXPECT_TRUE(q.on_ground());
}
