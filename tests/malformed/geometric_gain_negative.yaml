# expect: 'controller.gains.kp': expected a number in (0, 1e9] N/m, got -3
# at: geometric_gain_negative.yaml:7:15
name: m
duration: 1.0
controller:
  type: geometric
  gains: {kp: -3}
trajectory:
  type: setpoints
  points:
    - {t: 0.0, position: [0, 0, 1], rpy: [0, 0, 0]}
