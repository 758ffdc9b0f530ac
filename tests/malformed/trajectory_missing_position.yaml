# expect: missing required key 'position'
# at: trajectory_missing_position.yaml:11:7
name: m
duration: 1.0
controller:
  type: geometric
  rate: 1000
trajectory:
  type: setpoints
  points:
    - {t: 0.0, rpy: [0, 0, 0]}
