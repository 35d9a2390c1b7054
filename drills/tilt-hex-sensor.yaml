# Sensor faults: motion capture drops out for 0.2 s, then 30 ms of extra delay for 2 s,
# then 5x the Table III noise for 2 s.
name: tilt-hex-sensor
airframe: tilt-hex
wiring: sil
duration_s: 10
start_W_m: [0, 0, 1]
faults:
  - {at_s: 2, kind: sensor_dropout, for_s: 0.2}
  - {at_s: 3, kind: sensor_delay, delay_s: 0.03, for_s: 2}
  - {at_s: 5.5, kind: sensor_noise, scale: 5, for_s: 2}
