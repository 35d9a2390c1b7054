# Seed 000 Exp. 2-1 (Fig. 9): the Tilt-Hex loses rotor 3, the opposite rotor 6 is stopped,
# and the state error e_p = |e_p| + 1 s |v| settles within about 4 s.
name: tilt-hex-fig9
airframe: tilt-hex
wiring: sil
duration_s: 12
start_W_m: [0, 0, 1]
failsafe: {stop_opposite: always}
faults:
  - {at_s: 2, kind: rotor_fail, rotors: [3]}
