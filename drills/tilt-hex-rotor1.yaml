# The default drill (`./hil drill`): the Tilt-Hex of seed 000 Sec. VI hovering at 1 m; the
# ESC of rotor 1 fails at t = 5 s (motor stops, thrust halves every 0.1 s, failure flag
# raised). The controller sees the flag (polled every 10 ms), stops the opposite rotor 4 as
# the Tilt-Hex experiments did, and holds static hover on rotors 2, 3, 5, 6 (Exp. 1, Fig. 9).
name: tilt-hex-rotor1
description: "Tilt-Hex (35, 25, 0) hovering at 1 m, rotor 1 fails at 5 s"
airframe: tilt-hex
wiring: hil
time_mode: lockstep
duration_s: 20
seed: 1
start_W_m: [0, 0, 1]
faults:
  - {at_s: 5, kind: rotor_fail, rotors: [1]}
