# The ground station (the recorder) is killed and restarted 0.5 s later: the run log shows
# the gap and everything after the restart is recorded.
name: tilt-hex-ground-station-kill
airframe: tilt-hex
wiring: sil
duration_s: 6
start_W_m: [0, 0, 1]
faults:
  - {at_s: 2, kind: process_kill, node: ground_station, restart_after_s: 0.5}
