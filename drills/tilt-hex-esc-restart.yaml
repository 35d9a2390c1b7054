# The flight controller's side restarts the ESC of rotor 1 over DroneCAN (RestartNode, as
# the DroneCAN GUI tool or a flight controller sends it): the ESC stops its motor, ignores
# commands for its 500 ms of initialisation and says so (StatusExtended flag INITIALIZING).
# The controller takes that for a loss at once, holds the hover with rotors 1 and 4 off, and
# restarts them once the ESC obeys again (measured: detection 12 ms, peak 0.62 m).
name: tilt-hex-esc-restart
airframe: tilt-hex
wiring: hil
duration_s: 8
start_W_m: [0, 0, 1]
faults:
  - {at_s: 1, kind: esc_restart, rotors: [1]}
