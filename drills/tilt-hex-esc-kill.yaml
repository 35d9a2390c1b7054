# The ESC process of rotor 1 is killed: its node goes silent on the bus, its motor coasts
# down, the controller takes the silence (100 ms) for a rotor loss and holds the hover on the
# remaining rotors (opposite rotor 4 stopped too). The ESC is restarted 2 s (simulated) later,
# rejoins the bus at rest, and both rotors restart; past 16 Hz the healthy controller is back.
name: tilt-hex-esc-kill
airframe: tilt-hex
wiring: hil
duration_s: 10
start_W_m: [0, 0, 1]
faults:
  - {at_s: 1, kind: process_kill, node: esc1, restart_after_s: 2}
