# expect: 'limits.max_speed': expected a number in (0, inf) m/s, got -1
# at: limits_negative.yaml:13:14
name: m
duration: 1.0
controller:
  type: geometric
  rate: 1000
trajectory:
  type: setpoints
  points:
    - {t: 0.0, position: [0, 0, 1], rpy: [0, 0, 0]}
limits:
  max_speed: -1
