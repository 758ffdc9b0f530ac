# expect: expected one of setpoints, poses, constant_rate, segments, got 'spline'
# at: trajectory_bad_type.yaml:9:9
name: m
duration: 1.0
controller:
  type: geometric
  rate: 1000
trajectory:
  type: spline
  points:
    - {t: 0.0, position: [0, 0, 1]}
