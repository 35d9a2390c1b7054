# The flight controller's side restarts the ESC of rotor 1 over DroneCAN (RestartNode, as
# the DroneCAN GUI tool or a flight controller sends it): the ESC stops its motor and
# ignores commands for its 500 ms of initialisation, and obeys again after it. Our controller
# detects the loss (112 ms), stops rotor 4, restarts both as soon as rotor 1 answers and
# switches back to the healthy law at 1.52 s: measured, the vehicle is then lost (on the
# ground): a short ESC restart is a harder case for it than an ESC that stays away.
name: tilt-hex-esc-restart
airframe: tilt-hex
wiring: hil
duration_s: 8
start_W_m: [0, 0, 1]
faults:
  - {at_s: 1, kind: esc_restart, rotors: [1]}
