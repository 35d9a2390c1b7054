// Electrical model of a BLDC motor driving a propeller (seed 003, morbidi2018, Sec. III-A):
//   i = (T_f + T_L(w) + D_f w + (J_m + J_L) dw/dt) / K_T,   T_L(w) = c_tau w^2   (eq. 12)
//   e = R i + K_E w                                         (eq. 14, steady state, K_E = K_T)
//   P = e i,  E = integral of P dt                          (eq. 15 for one motor)
// Defaults: the FAST-Hex's MikroKopter MK3638 of seed 003 Table I. Used for the ESC's Status
// current/voltage; it is not yet checked against the paper's trajectory energies (Sec. IV),
// whose units for w in eq. 12 are ambiguous (Table I gives c_tau per (rev/s)^2).
#pragma once

namespace hil::core {

struct BldcParams {
  double K_T_NmpA = 9.5493 / 760.0;  // K_E = 9.5493 / K_V [V s/rad], K_V = 760 rpm/V; K_T = K_E
  double R_ohm = 0.07;
  double T_f_Nm = 4e-2;                                                               // motor friction torque
  double D_f_Nmsprad = 2e-4;                                                          // viscous damping
  double J_kgm2 = 1.531e-5 + 0.25 * 2 * 0.007 * (0.1524 - 0.004) * (0.1524 - 0.004);  // J_m + J_L (Table I)
  double supply_V = 14.8;                                                             // 4S LiPo (Sec. IV)
};

struct BldcOutput {
  double current_A = 0.0;
  double voltage_V = 0.0;  // across the motor, e
  double power_W = 0.0;    // e i (>= 0: no regeneration)
};

// w [rad/s] >= 0, dw/dt [rad/s^2], c_tau the rotor's drag coefficient [N m s^2].
inline BldcOutput bldc_electrical(const BldcParams& p, double w_radps, double w_dot_radps2, double c_tau_Nms2) {
  BldcOutput o;
  if (w_radps <= 0.0 && w_dot_radps2 <= 0.0) return o;  // stopped: no current
  const double torque = p.T_f_Nm + c_tau_Nms2 * w_radps * w_radps + p.D_f_Nmsprad * w_radps + p.J_kgm2 * w_dot_radps2;
  o.current_A = torque > 0.0 ? torque / p.K_T_NmpA : 0.0;      // eq. 12
  o.voltage_V = p.R_ohm * o.current_A + p.K_T_NmpA * w_radps;  // eq. 14
  o.power_W = o.voltage_V * o.current_A;
  return o;
}

}  // namespace hil::core
