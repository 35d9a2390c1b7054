#include "hil/core/geometry.hpp"

#include <cmath>
#include <numbers>

namespace hil::core {

Eigen::Matrix3d Rx(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()).toRotationMatrix(); }
Eigen::Matrix3d Ry(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY()).toRotationMatrix(); }
Eigen::Matrix3d Rz(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix(); }

namespace {

constexpr double kPi = std::numbers::pi;

// (-1)^(i-1) for 1-based i.
double alternating(int i) { return (i % 2 == 1) ? 1.0 : -1.0; }

SpinDirection alternate_spin(SpinDirection rotor1, int i) {
  if (i % 2 == 1) return rotor1;
  return rotor1 == SpinDirection::kCcw ? SpinDirection::kCw : SpinDirection::kCcw;
}

Rotor make_rotor(const Eigen::Vector3d& p, const Eigen::Vector3d& z, SpinDirection spin, const Propulsion& prop) {
  Rotor r;
  r.p_B_m = p;
  r.z_B = z.normalized();
  r.spin = spin;
  set_propulsion(r, prop);
  return r;
}

}  // namespace

void set_propulsion(Rotor& r, const Propulsion& p) {
  r.c_f_Ns2 = p.c_f_Ns2;
  r.c_tau_Nms2 = p.c_tau_Nms2;
  r.min_speed_radps = p.min_speed_radps;
  r.max_speed_radps = p.max_speed_radps;
  r.time_constant_s = p.time_constant_s;
}

std::vector<Rotor> make_hexarotor(const HexarotorGeometry& g, const Propulsion& prop) {
  std::vector<Rotor> rotors;
  for (int i = 1; i <= 6; ++i) {
    // eq. 31: theta_i = (i-1) pi/3 - (1 + (-1)^i) gamma / 2
    const double theta = (i - 1) * kPi / 3.0 - 0.5 * (1.0 - alternating(i)) * g.gamma_rad;
    Eigen::Vector3d p = Rz(theta) * Eigen::Vector3d(g.arm_length_m, 0.0, 0.0);
    p.z() = 0.5 * alternating(i) * g.coaxial_offset_m;
    // eq. 32: z_i = R_z(theta_i) R_x(alpha_i) R_y(beta) e3, alpha_i = (-1)^(i-1) alpha
    const Eigen::Vector3d z = Rz(theta) * Rx(alternating(i) * g.alpha_rad) * Ry(g.beta_rad) * Eigen::Vector3d::UnitZ();
    // eq. 33: c_tau_i = (-1)^(i-1) c_tau, spins alternate from rotor 1.
    rotors.push_back(make_rotor(p, z, alternate_spin(g.rotor1_spin, i), prop));
  }
  return rotors;
}

std::vector<Rotor> make_tilted_multirotor(const TiltedMultirotorGeometry& g, const Propulsion& prop) {
  std::vector<Rotor> rotors;
  for (int i = 1; i <= g.n; ++i) {
    // eq. 2.3: theta_i = (i-1) 2 pi/n - (1 + (-1)^i) phi / 2
    const double theta = (i - 1) * 2.0 * kPi / g.n - 0.5 * (1.0 - alternating(i)) * g.phi_rad;
    const Eigen::Vector3d p = g.arm_length_m * (Rz(theta) * Eigen::Vector3d::UnitX());
    // eq. 2.4: R_Pi = R_z(theta_i) R_x(alpha_i) R_y(beta_i), both tilts alternate.
    const Eigen::Vector3d z =
        Rz(theta) * Rx(alternating(i) * g.alpha_rad) * Ry(alternating(i) * g.beta_rad) * Eigen::Vector3d::UnitZ();
    rotors.push_back(make_rotor(p, z, alternate_spin(g.rotor1_spin, i), prop));
  }
  return rotors;
}

std::vector<Rotor> make_dual_tilt_hexarotor(const DualTiltHexarotorGeometry& g, const Propulsion& prop) {
  std::vector<Rotor> rotors;
  for (int i = 1; i <= 6; ++i) {
    const double theta = (i - 1) * kPi / 3.0;  // eq. 4a
    const Eigen::Vector3d p = g.arm_length_m * (Rz(theta) * Eigen::Vector3d::UnitX());
    // eq. 4b: R_Si = R_z((i-1) pi/3) R_x((-1)^(i-1) alpha) R_y(beta)
    const Eigen::Vector3d z = Rz(theta) * Rx(alternating(i) * g.alpha_rad) * Ry(g.beta_rad) * Eigen::Vector3d::UnitZ();
    rotors.push_back(make_rotor(p, z, alternate_spin(g.rotor1_spin, i), prop));
  }
  return rotors;
}

}  // namespace hil::core
