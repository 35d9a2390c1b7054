# The ground station (the recorder) is killed and restarted 0.5 s later: the run log shows
# the gap and everything after the restart is recorded (real time: the run goes on meanwhile).
name: tilt-hex-ground-station-kill
airframe: tilt-hex
wiring: sil
time_mode: realtime
duration_s: 6
start_W_m: [0, 0, 1]
faults:
  - {at_s: 2, kind: process_kill, node: ground_station, restart_after_s: 0.5}
