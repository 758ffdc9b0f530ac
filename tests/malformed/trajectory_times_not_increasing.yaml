# expect: times must increase strictly
# at: trajectory_times_not_increasing.yaml:12:11
name: m
duration: 1.0
controller:
  type: geometric
  rate: 1000
trajectory:
  type: poses
  points:
    - {t: 0.5, position: [0, 0, 1]}
    - {t: 0.5, position: [0, 0, 2]}
