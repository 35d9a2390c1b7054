#include "hil/core/rigid_body.hpp"

#include <algorithm>
#include <cmath>

namespace hil::core {

BodyWrench body_wrench(const Airframe& af, std::span<const double> speeds_radps) {
  BodyWrench w;
  const std::size_t n = std::min(af.rotors.size(), speeds_radps.size());
  for (std::size_t i = 0; i < n; ++i) {
    const Rotor& r = af.rotors[i];
    const double u = speeds_radps[i] * speeds_radps[i];
    const Eigen::Vector3d f = r.c_f_Ns2 * u * r.z_B;  // eq. 4: thrust c_f u_i z_i
    w.f_B_N += f;
    // eqs. 5 and 7: p_i x f_i plus drag -k_i c_tau u_i z_i
    w.tau_B_Nm += r.p_B_m.cross(f) - spin_sign(r.spin) * r.c_tau_Nms2 * u * r.z_B;
  }
  return w;
}

RigidBodyDerivative rigid_body_derivative(const Airframe& af, const RigidBodyState& x, const BodyWrench& w) {
  RigidBodyDerivative d;
  d.p_dot_W_mps = x.v_W_mps;
  // eq. 9: m p'' = -m g e3 + R F1 u. The quaternion need not be unit inside an RK4 stage, so
  // rotate with the normalised one.
  const Eigen::Quaterniond q = x.q_WB.normalized();
  d.v_dot_W_mps2 = q * w.f_B_N / af.mass_kg - af.gravity_mps2 * Eigen::Vector3d::UnitZ();
  // R' = R [omega]x  <=>  q' = 1/2 q (0, omega)
  const Eigen::Quaterniond omega_q(0.0, x.omega_B_radps.x(), x.omega_B_radps.y(), x.omega_B_radps.z());
  d.q_dot_WB = 0.5 * (x.q_WB * omega_q).coeffs();
  // eq. 10: J omega' = -omega x J omega + F2 u
  const Eigen::Vector3d& om = x.omega_B_radps;
  d.omega_dot_B_radps2 = af.J_B_kgm2.ldlt().solve(w.tau_B_Nm - om.cross(af.J_B_kgm2 * om));
  return d;
}

namespace {

RigidBodyState advance(const RigidBodyState& x, const RigidBodyDerivative& d, double h) {
  RigidBodyState y;
  y.p_W_m = x.p_W_m + h * d.p_dot_W_mps;
  y.v_W_mps = x.v_W_mps + h * d.v_dot_W_mps2;
  y.q_WB.coeffs() = x.q_WB.coeffs() + h * d.q_dot_WB;
  y.omega_B_radps = x.omega_B_radps + h * d.omega_dot_B_radps2;
  return y;
}

}  // namespace

RigidBodyState rk4_step(const Airframe& af, const RigidBodyState& x, const BodyWrench& w, double dt_s) {
  const RigidBodyDerivative k1 = rigid_body_derivative(af, x, w);
  const RigidBodyDerivative k2 = rigid_body_derivative(af, advance(x, k1, 0.5 * dt_s), w);
  const RigidBodyDerivative k3 = rigid_body_derivative(af, advance(x, k2, 0.5 * dt_s), w);
  const RigidBodyDerivative k4 = rigid_body_derivative(af, advance(x, k3, dt_s), w);
  const double h6 = dt_s / 6.0;
  RigidBodyState y;
  y.p_W_m = x.p_W_m + h6 * (k1.p_dot_W_mps + 2.0 * k2.p_dot_W_mps + 2.0 * k3.p_dot_W_mps + k4.p_dot_W_mps);
  y.v_W_mps = x.v_W_mps + h6 * (k1.v_dot_W_mps2 + 2.0 * k2.v_dot_W_mps2 + 2.0 * k3.v_dot_W_mps2 + k4.v_dot_W_mps2);
  y.q_WB.coeffs() = x.q_WB.coeffs() + h6 * (k1.q_dot_WB + 2.0 * k2.q_dot_WB + 2.0 * k3.q_dot_WB + k4.q_dot_WB);
  y.q_WB.normalize();
  y.omega_B_radps = x.omega_B_radps + h6 * (k1.omega_dot_B_radps2 + 2.0 * k2.omega_dot_B_radps2 + 2.0 * k3.omega_dot_B_radps2 +
                                            k4.omega_dot_B_radps2);
  return y;
}

RigidBodyState rk4_step(const Airframe& af, const RigidBodyState& x, std::span<const double> speeds_radps, double dt_s) {
  return rk4_step(af, x, body_wrench(af, speeds_radps), dt_s);
}

double attitude_error_rad(const Eigen::Quaterniond& q_a, const Eigen::Quaterniond& q_b) {
  return q_a.normalized().angularDistance(q_b.normalized());
}

}  // namespace hil::core
