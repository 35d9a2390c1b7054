# FAST-Hex, the hexarotor with dual-tilting propellers of seed 003 (morbidi2018), Table I:
#  m = 2.4 kg, J = diag(1.1549e-2, 1.1368e-2, 1.9444e-2) kg m^2, l = 0.315 m,
#  c_f = 9.902e-4 N s^2 and c_tau = 1.896e-5 N m s^2 per (rev/s)^2 -> per (rad/s)^2:
#  2.50821e-5 and 4.80263e-7 (c_tau / c_f = 1.91e-2 m as in the table), w_max = 750 rad/s,
#  g = 9.8066 m/s^2 (Sec. II-A). Tilt alpha = 55 deg, beta = 15 deg: the tilted case of
#  Sec. IV (Fig. 6). The paper gives no minimum speed: 0. Motor 5 ms (seed 000 Sec. VII).
name: fast-hex
description: "FAST-Hex dual-tilt hexarotor at alpha 55 deg, beta 15 deg (seed 003)"
mass_kg: 2.4
inertia_kgm2: [1.1549e-2, 1.1368e-2, 1.9444e-2]
gravity_mps2: 9.8066
propulsion:
  c_f_Ns2: 2.50821e-5
  c_tau_Nms2: 4.80263e-7
  min_speed_radps: 0.0
  max_speed_radps: 750.0
  time_constant_s: 0.005
generator:
  type: dual_tilt_hexarotor
  alpha_deg: 55
  beta_deg: 15
  arm_length_m: 0.315
# Attitude gains: the defaults' shape (k_R = J w^2, k_omega = 2 zeta J w, zeta = 0.9) at
# w = 10 rad/s instead of 15. Why: after a rotor loss (and the opposite rotor stopped) the
# FAST-Hex hovers tilted 36 deg on four rotors at 78 % of max speed, and with the 15 rad/s loop
# the Table III sensor and motor noise keep |omega| at 0.016-0.019 rad/s rms with peaks of
# 0.037-0.050 rad/s: at the 0.05 rad/s of the "recovered" criterion it was down to the noise
# realisation whether a run ended with 2 s held (rotor 1 and rotor 4 losses stop the same
# rotors; one ended degraded, the other recovered only after 5.6 s). At 10 rad/s the floor is
# 0.011-0.014 rad/s rms, peaks 0.027-0.037, and every loss settles in 2.5-2.9 s (seeds 1-3).
# (Lowering only the body-z gains, as beta-hex does, is no cure here: the failed FAST-Hex hovers
# tilted, so body z is not its yaw; tried, rotor 1 loss: peak 0.55 m, recovery 6.2 s.)
controller:
  k_R: [1.1549, 1.1368, 1.9444]
  k_omega: [0.2079, 0.2046, 0.3500]
