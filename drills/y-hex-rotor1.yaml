# Seed 000 Sec. VII: the Y-shaped (0, 0, 60 deg) hexarotor in the realistic simulation
# (12 ms delay, 100 Hz feedback, Table III noise, 10-bit ESC, 5 ms motor, 0.1 s decay),
# hovering; rotor 1 fails at t = 3 s; the position at the failure becomes the reference and
# the opposite rotor keeps spinning ("not advisable" to stop it on a Y-shape). The paper
# reports a peak position error of 0.46 m about 1.1 s after the failure, then convergence.
# SIL: the paper's is a simulation (add --hil for the bus).
name: y-hex-rotor1
airframe: y-hex
wiring: sil
duration_s: 10
start_W_m: [0, 0, 1]
failsafe: {stop_opposite: never, hold_position_on_failure: true}
faults:
  - {at_s: 3, kind: rotor_fail, rotors: [1]}
