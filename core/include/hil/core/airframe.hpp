// The physical description of a multirotor: rigid body plus n fixed rotors.
// Conventions (docs/airframes.md): body frame B at the CoM, SI units, spin rates in rad/s,
// input u_i = w_i^2 >= 0. Rotor i produces thrust c_f u_i z_i at p_i and drag torque
// -k_i c_tau u_i z_i with k_i = +1 for CCW (seed 000 eqs. 4-5 with c_tau_i = -k_i c_tau^+).
#pragma once

#include <Eigen/Dense>
#include <string>
#include <vector>

namespace hil::core {

enum class SpinDirection { kCcw, kCw };

inline int spin_sign(SpinDirection s) { return s == SpinDirection::kCcw ? +1 : -1; }
inline const char* to_string(SpinDirection s) { return s == SpinDirection::kCcw ? "ccw" : "cw"; }

struct Rotor {
  Eigen::Vector3d p_B_m = Eigen::Vector3d::Zero();  // rotor centre in B
  Eigen::Vector3d z_B = Eigen::Vector3d::UnitZ();   // unit spin axis (thrust direction) in B
  double c_f_Ns2 = 0.0;                             // thrust coefficient: |f| = c_f w^2   [N/(rad/s)^2]
  double c_tau_Nms2 = 0.0;                          // drag coefficient c_tau^+ > 0: |tau_d| = c_tau w^2 [N m/(rad/s)^2]
  SpinDirection spin = SpinDirection::kCcw;
  double min_speed_radps = 0.0;
  double max_speed_radps = 0.0;
  double time_constant_s = 0.005;  // first-order motor 1/(1 + T s), seed 000 Sec. VII

  // Largest input u = w^2 the rotor can produce.
  double max_input() const { return max_speed_radps * max_speed_radps; }
  double min_input() const { return min_speed_radps * min_speed_radps; }
};

struct Airframe {
  std::string name;
  std::string description;
  double mass_kg = 0.0;
  Eigen::Matrix3d J_B_kgm2 = Eigen::Matrix3d::Identity();
  double gravity_mps2 = 9.81;
  std::vector<Rotor> rotors;

  int n_rotors() const { return static_cast<int>(rotors.size()); }
  double weight_N() const { return mass_kg * gravity_mps2; }
};

}  // namespace hil::core
