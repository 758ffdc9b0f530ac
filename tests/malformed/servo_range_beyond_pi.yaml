# expect: the servo range must lie within [-pi, pi] rad
# at: vehicles/servo_range_beyond_pi.yaml:6:3 | vehicles/servo_range_beyond_pi.yaml:6:14
name: m
duration: 1.0
vehicle: vehicles/servo_range_beyond_pi.yaml
controller:
  type: open_loop
  schedule:
    - {t: 0.0, alpha: [0, 0, 0, 0], beta: [0, 0, 0, 0], omega: [600, 600, 600, 600]}
