# expect: 'rate' applies to type: constant_rate only
# at: trajectory_rate_without_constant_rate.yaml:10:9
name: m
duration: 1.0
controller:
  type: geometric
  rate: 1000
trajectory:
  type: setpoints
  rate: [0, 0, 1]
  points:
    - {t: 0.0, position: [0, 0, 1]}
