# expect: 'controller.gains.kq': unknown key
# at: geometric_unknown_gain.yaml:7:11
name: m
duration: 1.0
controller:
  type: geometric
  gains: {kq: 3}
trajectory:
  type: setpoints
  points:
    - {t: 0.0, position: [0, 0, 1], rpy: [0, 0, 0]}
