# The controller process is killed (SIGKILL) for 200 ms and restarted while the Tilt-Hex
# hovers, in real time: the motors hold the last command until their 200 ms timeout.
name: tilt-hex-controller-kill
airframe: tilt-hex
wiring: sil
time_mode: realtime
duration_s: 8
start_W_m: [0, 0, 1]
faults:
  - {at_s: 3, kind: process_kill, node: controller, restart_after_s: 0.2}
