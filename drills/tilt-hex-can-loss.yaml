# 10 % of the command and ESC frames are lost for 3 s: the ESCs keep their last command,
# the bridge the last status; the Tilt-Hex keeps hovering.
name: tilt-hex-can-loss
airframe: tilt-hex
wiring: hil
duration_s: 7
start_W_m: [0, 0, 1]
faults:
  - {at_s: 1, kind: can_loss, rate: 0.1, for_s: 3}
