# expect: give either 'quaternion' or 'rpy', not both
# at: trajectory_both_rpy_and_quaternion.yaml:11:7
name: m
duration: 1.0
controller:
  type: geometric
  rate: 1000
trajectory:
  type: setpoints
  points:
    - {t: 0.0, position: [0, 0, 1], rpy: [0, 0, 0], quaternion: [1, 0, 0, 0]}
