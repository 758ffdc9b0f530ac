# expect: expected speed_min < speed_max
# at: vehicles/speed_min_ge_max.yaml:6:3 | vehicles/speed_min_ge_max.yaml:6:14 | vehicles/speed_min_ge_max.yaml:7:3 | vehicles/speed_min_ge_max.yaml:7:14
name: m
duration: 1.0
vehicle: vehicles/speed_min_ge_max.yaml
controller:
  type: open_loop
  schedule:
    - {t: 0.0, alpha: [0, 0, 0, 0], beta: [0, 0, 0, 0], omega: [600, 600, 600, 600]}
