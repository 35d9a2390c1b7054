# Seed 000 Table II: the alpha-hex cannot hover statically after losing any one rotor. The
# controller descends on the remaining rotors and the drill reports static hover lost.
name: alpha-hex-rotor1
airframe: alpha-hex
wiring: sil
duration_s: 8
start_W_m: [0, 0, 1]
faults:
  - {at_s: 2, kind: rotor_fail, rotors: [1]}
