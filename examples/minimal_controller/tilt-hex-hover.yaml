# A fault-free drill for a first controller: the Tilt-Hex hovering at 1 m for 10 s (SIL).
#   hil drill examples/minimal_controller/tilt-hex-hover.yaml --controller build/minimal_controller
name: tilt-hex-hover
description: "Tilt-Hex hovering at 1 m for 10 s, no fault"
airframe: tilt-hex
wiring: sil
time_mode: lockstep
duration_s: 10
seed: 1
start_W_m: [0, 0, 1]
