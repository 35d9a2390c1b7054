# The ESC process of rotor 1 is killed: its node goes silent on the bus, the bridge reports
# it offline after 300 ms, the controller treats it as a rotor loss and recovers on the
# remaining rotors. The ESC is restarted 5 s (wall) later.
name: tilt-hex-esc-kill
airframe: tilt-hex
wiring: hil
duration_s: 6
start_W_m: [0, 0, 1]
faults:
  - {at_s: 1, kind: process_kill, node: esc1, restart_after_s: 5}
