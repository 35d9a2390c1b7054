# The default drill (drills/tilt-hex-rotor1.yaml), flown by our own hil-controller started as
# a controller of somebody else's would be (docs/controller.md): through `controller:`, found
# in $PATH (put the testbed's build/bin directory there), its run configuration given by the
# {run_config} placeholder. In lockstep it records the same log bytes as the built-in path.
#   PATH=$PWD/build/bin:$PATH hil drill examples/hil_controller_as_foreign/tilt-hex-rotor1.yaml --sil
name: tilt-hex-rotor1-as-foreign
description: "Tilt-Hex (35, 25, 0) hovering at 1 m, rotor 1 fails at 5 s; hil-controller as a foreign controller"
airframe: tilt-hex
wiring: hil
time_mode: lockstep
duration_s: 20
seed: 1
start_W_m: [0, 0, 1]
controller: {command: "hil-controller --run-config {run_config}", version: "built from this tree"}
faults:
  - {at_s: 5, kind: rotor_fail, rotors: [1]}
