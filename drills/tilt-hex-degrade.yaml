# Rotor 1 keeps spinning as commanded but loses 20 % of its thrust at 1 s (a damaged
# propeller): the ESC raises DEGRADED, no loss is detected (the speed follows the command),
# and the position loop holds the Tilt-Hex with a small offset. In HIL the ESC carries out
# the fault and the plant feels it through the motor wiring, as the SIL plant does.
name: tilt-hex-degrade
description: "Tilt-Hex hovering at 1 m, rotor 1 loses 20 % of its thrust at 1 s"
airframe: tilt-hex
wiring: hil
time_mode: lockstep
duration_s: 6
seed: 1
start_W_m: [0, 0, 1]
faults:
  - {at_s: 1, kind: rotor_degrade, rotors: [1], thrust_fraction: 0.8}
