# The flight controller's side restarts the ESC of rotor 1 over DroneCAN (RestartNode, as
# the DroneCAN GUI tool or a flight controller sends it): the ESC stops its motor and
# ignores commands for its 500 ms of initialisation, the controller takes the stopped rotor
# for a loss and holds the hover on the remaining rotors; the ESC obeys again after it.
name: tilt-hex-esc-restart
airframe: tilt-hex
wiring: hil
duration_s: 8
start_W_m: [0, 0, 1]
faults:
  - {at_s: 1, kind: esc_restart, rotors: [1]}
