# airframes/tilt-hex.yaml with the failed controller on the limit-respecting allocation (issue 13,
# core/limit_allocator.hpp) for campaigns/hexarotors-pairs-limits.yaml. Everything else is a
# copy of airframes/tilt-hex.yaml (config/tests checks that they agree).
name: tilt-hex-limits
description: "Tilt-Hex, (35, 25, 0) deg hexarotor, fully actuated and fully robust (seed 000)"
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
  alpha_deg: 35
  beta_deg: 25
  gamma_deg: 0
  arm_length_m: 0.3726
failsafe:
  allocation: limits
