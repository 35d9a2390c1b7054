# Seed 000 Exp. 1 (Fig. 6): rotor 1 fails, rotor 4 is stopped, the failed controller holds
# static hover; at 12 s the ESC is restored, both rotors restart, and past 16 Hz the healthy
# controller takes over and returns smoothly to the level reference.
name: tilt-hex-restart
airframe: tilt-hex
wiring: sil
duration_s: 22
start_W_m: [0, 0, 1]
faults:
  - {at_s: 4, kind: rotor_fail, rotors: [1]}
  - {at_s: 12, kind: rotor_restore, rotors: [1]}
