// The geometric controller in closed loop with a minimal integration of seed 000
// eqs. 9-10 (written here, independent of the plant), plus its wrench-mapper contract.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "hil/core/controller.hpp"
#include "hil/core/geometry.hpp"

using namespace hil::core;

namespace {
constexpr double kDeg = std::numbers::pi / 180.0;

Airframe tilted_quad() {  // thesis Table 7.1
  Airframe af;
  af.name = "tilted-quad";
  af.mass_kg = 3.0;
  af.J_B_kgm2 = Eigen::Vector3d(0.050, 0.052, 0.080).asDiagonal();
  af.gravity_mps2 = 9.81;
  af.rotors = make_tilted_multirotor({4, 0.0, 35 * kDeg, 25 * kDeg, 0.525, SpinDirection::kCcw},
                                     {0.01, 0.002, 0.0, std::sqrt(15.0 / 0.01), 0.005});
  return af;
}

Airframe tilt_hex() {
  Airframe af;
  af.name = "tilt-hex";
  af.mass_kg = 1.8;
  af.J_B_kgm2 = Eigen::Vector3d(1.1549e-2, 1.1368e-2, 1.9444e-2).asDiagonal();
  af.gravity_mps2 = 9.81;
  af.rotors =
      make_hexarotor({35 * kDeg, 25 * kDeg, 0, 0.3726, 0, SpinDirection::kCw}, {2.50821e-5, 4.80263e-7, 100.53, 691.69, 0.005});
  return af;
}

ControllerGains thesis_gains() {  // thesis eq. 7.6
  ControllerGains g;
  g.k_p.setConstant(0.55);
  g.k_v.setConstant(2.06);
  g.k_R.setConstant(8.16);
  g.k_omega.setConstant(0.7);
  return g;
}

// Semi-implicit Euler of m p'' = -m g e3 + R F1 u, J w' = -w x J w + F2 u, R' = R [w]x.
void integrate(const Airframe& af, const RotorVector& omega, double dt, MeasuredState& x) {
  Eigen::Vector3d f = Eigen::Vector3d::Zero(), tau = Eigen::Vector3d::Zero();
  for (int i = 0; i < af.n_rotors(); ++i) {
    const Rotor& r = af.rotors[static_cast<size_t>(i)];
    const double u = omega[i] * omega[i];
    f += r.c_f_Ns2 * u * r.z_B;
    tau += (r.c_f_Ns2 * r.p_B_m.cross(r.z_B) - spin_sign(r.spin) * r.c_tau_Nms2 * r.z_B) * u;
  }
  const Eigen::Vector3d w = x.omega_B_radps;
  x.v_W_mps += dt * (x.R_WB * f / af.mass_kg - af.gravity_mps2 * Eigen::Vector3d::UnitZ());
  x.p_W_m += dt * x.v_W_mps;
  x.omega_B_radps += dt * af.J_B_kgm2.inverse() * (tau - w.cross(af.J_B_kgm2 * w));
  const Eigen::Vector3d dw = x.omega_B_radps * dt;
  if (dw.norm() > 0) x.R_WB = x.R_WB * Eigen::AngleAxisd(dw.norm(), dw.normalized()).toRotationMatrix();
}

struct Flight {
  double max_psi = 0.0;
  MeasuredState final_state;
};

Flight fly(const Airframe& af, const ControllerConfig& cfg, MeasuredState x, const ControllerReference& ref, double duration_s) {
  GeometricController ctl(af, cfg);
  ControllerOutput out;
  Flight flight;
  const double dt_control = 0.002, dt_physics = 0.0005;
  for (double t = 0; t < duration_s; t += dt_control) {
    ctl.update(x, ref, dt_control, out);
    flight.max_psi = std::max(flight.max_psi, out.psi);
    for (int k = 0; k < 4; ++k) integrate(af, out.omega_cmd_radps, dt_physics, x);
  }
  flight.final_state = x;
  return flight;
}
}  // namespace

TEST(Controller, ThesisQuadReachesTheStandardManoeuvreTarget) {
  ControllerConfig cfg;
  cfg.gains = thesis_gains();
  ControllerReference ref;
  ref.p_W_m = {15, 10, 20};  // thesis eq. 7.7
  const Flight f = fly(tilted_quad(), cfg, MeasuredState{}, ref, 25.0);
  EXPECT_LT((f.final_state.p_W_m - ref.p_W_m).norm(), 0.1);
  EXPECT_LT(f.final_state.v_W_mps.norm(), 0.05);
  EXPECT_LT(f.max_psi, 1.0);  // thesis Sec. 7.3.1: Psi < 1 throughout
}

TEST(Controller, ThesisQuadRecoversFromAnEightyNineDegreeRoll) {
  ControllerConfig cfg;
  cfg.gains = thesis_gains();
  MeasuredState x;
  x.R_WB = Eigen::AngleAxisd(89 * kDeg, Eigen::Vector3d::UnitX()).toRotationMatrix();
  GeometricController ctl(tilted_quad(), cfg);
  ControllerOutput out;
  ctl.update(x, ControllerReference{}, 0.002, out);
  // R_d = I at the start (f_r = m g e3, d* = e3), so Psi(0) = 1 - cos 89 deg = 0.9825: the
  // thesis' "approximately 0.985" (Sec. 7.3.3).
  EXPECT_NEAR(out.psi, 1.0 - std::cos(89 * kDeg), 1e-9);
  const Flight f = fly(tilted_quad(), cfg, x, ControllerReference{}, 15.0);
  EXPECT_LT(f.final_state.p_W_m.norm(), 0.1);
}

TEST(Controller, TiltHexHoldsATenDegreeRollInFullPose) {
  const Airframe af = tilt_hex();
  ControllerConfig cfg;
  cfg.gains = default_gains(af);
  ControllerReference ref;
  ref.p_W_m = {0, 0, 1};
  ref.R_WR = Eigen::AngleAxisd(10 * kDeg, Eigen::Vector3d::UnitX()).toRotationMatrix();
  MeasuredState x;
  x.p_W_m = {0.2, -0.1, 0.8};
  const Flight f = fly(af, cfg, x, ref, 10.0);
  EXPECT_LT((f.final_state.p_W_m - ref.p_W_m).norm(), 0.01);
  const Eigen::AngleAxisd err(ref.R_WR.transpose() * f.final_state.R_WB);
  EXPECT_LT(err.angle(), 0.2 * kDeg);
}

TEST(Controller, WrenchMapperRealisesTheMomentExactlyWhenUnsaturated) {
  const Airframe af = tilted_quad();
  ControllerConfig cfg;
  cfg.gains = thesis_gains();
  GeometricController ctl(af, cfg);
  MeasuredState x;
  x.p_W_m = {0.1, 0.0, -0.05};
  x.R_WB = Eigen::AngleAxisd(5 * kDeg, Eigen::Vector3d(1, 1, 0).normalized()).toRotationMatrix();
  x.omega_B_radps = {0.1, -0.05, 0.02};
  ControllerOutput out;
  ctl.update(x, ControllerReference{}, 0.002, out);
  ASSERT_EQ(out.saturated_mask, 0u);
  ASSERT_FALSE(out.moment_scaled);
  Eigen::Vector3d tau = Eigen::Vector3d::Zero(), f_B = Eigen::Vector3d::Zero();
  for (int i = 0; i < 4; ++i) {
    const Rotor& r = af.rotors[static_cast<size_t>(i)];
    const double u = out.omega_cmd_radps[i] * out.omega_cmd_radps[i];
    tau += (r.c_f_Ns2 * r.p_B_m.cross(r.z_B) - spin_sign(r.spin) * r.c_tau_Nms2 * r.z_B) * u;
    f_B += r.c_f_Ns2 * u * r.z_B;
  }
  EXPECT_LT((tau - out.tau_r_B_Nm).norm(), 1e-9);
  // Along d* the force matches the reference force's projection (5.16-5.17).
  const Eigen::Vector3d Rd = x.R_WB * ctl.d_star_B();
  EXPECT_NEAR((x.R_WB * f_B).dot(Rd), out.f_r_W_N.dot(Rd), 1e-9);
}

TEST(Controller, SaturationKeepsSpeedsInLimitsAndScalesTheMoment) {
  const Airframe af = tilt_hex();
  ControllerConfig cfg;
  cfg.gains = default_gains(af);
  cfg.gains.k_R *= 50;  // provoke a moment the rotors cannot give
  cfg.law = ControlLawChoice::kStaticHover;
  GeometricController ctl(af, cfg);
  MeasuredState x;
  x.R_WB = Eigen::AngleAxisd(120 * kDeg, Eigen::Vector3d::UnitY()).toRotationMatrix();
  ControllerOutput out;
  ctl.update(x, ControllerReference{}, 0.002, out);
  EXPECT_TRUE(out.moment_scaled);
  EXPECT_NE(out.saturated_mask, 0u);
  for (int i = 0; i < 6; ++i) {
    EXPECT_GE(out.omega_cmd_radps[i], 100.53 - 1e-9);
    EXPECT_LE(out.omega_cmd_radps[i], 691.69 + 1e-9);
  }
}

TEST(Controller, RefusesAnAirframeThatCannotHover) {
  Airframe af = tilt_hex();
  af.rotors = make_hexarotor({0, 0, 0, 0.3726, 0, SpinDirection::kCw}, {2.5e-5, 4.8e-7, 0, 700, 0.005});
  ControllerConfig cfg;
  try {
    GeometricController ctl(af, cfg, 1u << 0);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("not statically hoverable"), std::string::npos);
  }
  EXPECT_NO_THROW(GeometricController(af, cfg, 0));
}

TEST(Controller, FailedRotorGetsNoCommand) {
  const Airframe af = tilt_hex();
  ControllerConfig cfg;
  cfg.gains = default_gains(af);
  GeometricController ctl(af, cfg, (1u << 0) | (1u << 3));
  EXPECT_FALSE(ctl.full_pose_capable());
  ControllerOutput out;
  MeasuredState x;
  x.R_WB = Eigen::Quaterniond::FromTwoVectors(ctl.d_star_B(), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  ctl.update(x, ControllerReference{}, 0.002, out);
  EXPECT_EQ(out.omega_cmd_radps[0], 0.0);
  EXPECT_EQ(out.omega_cmd_radps[3], 0.0);
  EXPECT_GT(out.omega_cmd_radps[1], 100.0);
}
