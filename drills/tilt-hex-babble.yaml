# A babbling node floods the bus with random extended frames (cangen -g 0) for 1 s (wall)
# while the Tilt-Hex hovers: the bridge and the ESCs count and ignore them.
name: tilt-hex-babble
airframe: tilt-hex
wiring: hil
duration_s: 4
start_W_m: [0, 0, 1]
faults:
  - {at_s: 1, kind: can_babble, for_s: 1}
