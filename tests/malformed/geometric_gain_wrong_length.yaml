# expect: 'controller.gains.kR': expected a sequence of 3 finite numbers, got a sequence of 2
# at: geometric_gain_wrong_length.yaml:7:15
name: m
duration: 1.0
controller:
  type: geometric
  gains: {kR: [1, 2]}
trajectory:
  type: setpoints
  points:
    - {t: 0.0, position: [0, 0, 1], rpy: [0, 0, 0]}
