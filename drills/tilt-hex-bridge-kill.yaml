# The CAN bridge is killed for good: the ESCs stop hearing commands and zero their outputs
# after their 200 ms timeout; the plant hears no more telemetry and the drill reports the loss.
name: tilt-hex-bridge-kill
airframe: tilt-hex
wiring: hil
duration_s: 4
start_W_m: [0, 0, 1]
faults:
  - {at_s: 1, kind: process_kill, node: can_bridge}
