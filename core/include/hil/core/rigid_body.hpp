// Equations of motion of a generically tilted multirotor (seed 000 eqs. 9-10):
//   p' = v,                      m v' = -m g e3 + R F1 u,
//   R' = R [omega]x,             J omega' = -omega x J omega + F2 u,      u_i = w_i^2,
// with R = R_WB (q_WB), v in W and omega in B. rk4_step() integrates them with the classical
// fourth-order Runge-Kutta method and a zero-order hold on the rotor speeds; it is the
// independent reference the Bullet plant is validated against. No allocation, no throw.
#pragma once

#include <span>

#include "hil/core/airframe.hpp"

namespace hil::core {

struct RigidBodyState {
  Eigen::Vector3d p_W_m = Eigen::Vector3d::Zero();           // CoM position in W
  Eigen::Vector3d v_W_mps = Eigen::Vector3d::Zero();         // CoM velocity in W
  Eigen::Quaterniond q_WB = Eigen::Quaterniond::Identity();  // attitude R_WB
  Eigen::Vector3d omega_B_radps = Eigen::Vector3d::Zero();   // angular velocity of B in B
};

// Total rotor force and moment about the CoM in B for speeds w (eqs. 4-8: f = F1 u, tau = F2 u).
struct BodyWrench {
  Eigen::Vector3d f_B_N = Eigen::Vector3d::Zero();
  Eigen::Vector3d tau_B_Nm = Eigen::Vector3d::Zero();
};
// speeds_radps[i] drives rotor i; missing entries count as 0, extra ones are ignored.
BodyWrench body_wrench(const Airframe& af, std::span<const double> speeds_radps);

// Time derivative of the state (eqs. 9-10), quaternion kinematics q' = 1/2 q (0, omega).
struct RigidBodyDerivative {
  Eigen::Vector3d p_dot_W_mps = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_dot_W_mps2 = Eigen::Vector3d::Zero();
  Eigen::Vector4d q_dot_WB = Eigen::Vector4d::Zero();  // (x, y, z, w) like Quaterniond::coeffs()
  Eigen::Vector3d omega_dot_B_radps2 = Eigen::Vector3d::Zero();
};
RigidBodyDerivative rigid_body_derivative(const Airframe& af, const RigidBodyState& x, const BodyWrench& w);

// One RK4 step of dt_s with the rotor speeds held constant; q_WB renormalised after the step.
RigidBodyState rk4_step(const Airframe& af, const RigidBodyState& x, std::span<const double> speeds_radps, double dt_s);
// The same with a precomputed wrench (constant in B while u is held).
RigidBodyState rk4_step(const Airframe& af, const RigidBodyState& x, const BodyWrench& w, double dt_s);

// Geodesic distance |log(R_a^T R_b)| between two attitudes [rad].
double attitude_error_rad(const Eigen::Quaterniond& q_a, const Eigen::Quaterniond& q_b);

}  // namespace hil::core
