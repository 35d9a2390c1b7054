# (0, 20, 0) deg member of the seed 000 (alpha, beta, gamma) hexarotor family (eqs. 31-33).
# Mass, inertia, arm and propulsion are the Tilt-Hex's (see tilt-hex.yaml for their
# sources) so that only the angles differ between the shipped hexarotors.
name: beta-hex
description: "(0, 20, 0) deg hexarotor: beta makes it fully robust (Prop. 7)"
mass_kg: 1.8
inertia_kgm2: [1.1549e-2, 1.1368e-2, 1.9444e-2]
gravity_mps2: 9.81
propulsion:
  c_f_Ns2: 2.50821e-5
  c_tau_Nms2: 4.80263e-7
  min_speed_radps: 100.53
  max_speed_radps: 691.69
  time_constant_s: 0.005
generator:
  type: hexarotor
  alpha_deg: 0
  beta_deg: 20
  gamma_deg: 0
  arm_length_m: 0.3726
# Attitude gains: roll and pitch are the defaults (J w^2 and 2 zeta J w, w = 15 rad/s,
# zeta = 0.9); yaw is placed at w = 3 rad/s: k_R_z = J_z 3^2, k_omega_z = 2 0.9 J_z 3.
# Why: when a rotor fails the failsafe also stops the opposite one (that pair loss hovers with
# margin 0.25, the single loss needs rotors below min speed), and on the four rotors left the
# (0, 20, 0) hexarotor barely produces yaw: the smallest singular value of F2 is 2.9e-8 N m
# per (rad/s)^2 (roll, pitch 8.8e-6 and 1.5e-5) and the hover leaves only ~0.010 N m of yaw
# moment inside the rotor limits. The default yaw gains (4.37 N m/rad, 0.525 N m s) turn the
# Table III attitude noise (1.2 mrad) alone into ~0.005 N m rms: the rotors kept hitting their
# speed limits, the clipped input leaked into roll and |omega| stayed at 0.07 rad/s rms
# (peaks 0.27) after every loss, never settling. At 3 rad/s the noise asks ~4e-4 N m and every
# loss settles within ~1.7 s (hil campaign campaigns/hexarotors-single.yaml).
controller:
  k_R: [2.5985, 2.5578, 0.1750]
  k_omega: [0.3118, 0.3069, 0.1050]
