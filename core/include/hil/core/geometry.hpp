// Rotor-geometry generators for the airframe families of the seed papers.
#pragma once

#include "hil/core/airframe.hpp"

namespace hil::core {

Eigen::Matrix3d Rx(double angle_rad);
Eigen::Matrix3d Ry(double angle_rad);
Eigen::Matrix3d Rz(double angle_rad);

// Propeller/motor data shared by all rotors of a generated airframe.
struct Propulsion {
  double c_f_Ns2 = 0.0;
  double c_tau_Nms2 = 0.0;
  double min_speed_radps = 0.0;
  double max_speed_radps = 0.0;
  double time_constant_s = 0.005;
};
// `r` with the propulsion `p` (its coefficients, speed limits and motor time constant).
void set_propulsion(Rotor& r, const Propulsion& p);

// Seed 000 (alpha, beta, gamma)-hexarotor, eqs. 31-33:
//   p_i = R_z((i-1) pi/3 - (1 + (-1)^i) gamma / 2) l e1,
//   z_i = R_z(theta_i) R_x(alpha_i) R_y(beta) e3 with alpha_i = (-1)^(i-1) alpha,
//   c_tau_i = (-1)^(i-1) c_tau: rotor 1 is CW (c_tau_1 > 0 in the paper's sign).
// coaxial_offset_m moves odd rotors up and even rotors down by half of it, so that
// a Y-shape (gamma = 60 deg), whose rotor pairs coincide, is physically buildable.
struct HexarotorGeometry {
  double alpha_rad = 0.0;
  double beta_rad = 0.0;
  double gamma_rad = 0.0;
  double arm_length_m = 0.0;
  double coaxial_offset_m = 0.0;
  SpinDirection rotor1_spin = SpinDirection::kCw;
};
std::vector<Rotor> make_hexarotor(const HexarotorGeometry& g, const Propulsion& prop);

// Thesis (orelli2025) tilted n-rotor, eqs. 2.3-2.4:
//   p_i = l R_z(theta_i) e1, theta_i = (i-1) 2 pi/n - (1 + (-1)^i) phi / 2,
//   R_Pi = R_z(theta_i) R_x(alpha_i) R_y(beta_i), alpha_i = (-1)^(i-1) alpha,
//   beta_i = (-1)^(i-1) beta; rotor 1 is CCW (k_1 = +1) and spins alternate.
struct TiltedMultirotorGeometry {
  int n = 4;
  double phi_rad = 0.0;
  double alpha_rad = 0.0;
  double beta_rad = 0.0;
  double arm_length_m = 0.0;
  SpinDirection rotor1_spin = SpinDirection::kCcw;
};
std::vector<Rotor> make_tilted_multirotor(const TiltedMultirotorGeometry& g, const Propulsion& prop);

// Seed 003 (morbidi2018) hexarotor with dual-tilting propellers, eq. 4:
//   p_i = l R_z((i-1) pi/3) e1, R_Si = R_z((i-1) pi/3) R_x((-1)^(i-1) alpha) R_y(beta),
//   odd rotors CW (eq. 3b drag sign (-1)^(i-1)).
struct DualTiltHexarotorGeometry {
  double alpha_rad = 0.0;
  double beta_rad = 0.0;
  double arm_length_m = 0.0;
  SpinDirection rotor1_spin = SpinDirection::kCw;
};
std::vector<Rotor> make_dual_tilt_hexarotor(const DualTiltHexarotorGeometry& g, const Propulsion& prop);

}  // namespace hil::core
