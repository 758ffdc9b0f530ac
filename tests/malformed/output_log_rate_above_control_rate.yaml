# expect: the log rate must divide the control rate
# at: output_log_rate_above_control_rate.yaml:13:13
name: m
duration: 1.0
controller:
  type: geometric
  rate: 1000
trajectory:
  type: setpoints
  points:
    - {t: 0.0, position: [0, 0, 1], rpy: [0, 0, 0]}
output:
  log_rate: 2000
