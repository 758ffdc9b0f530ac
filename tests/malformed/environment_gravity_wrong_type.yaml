# expect: 'environment.gravity': expected a sequence of 3 finite numbers
# at: environment_gravity_wrong_type.yaml:13:12
name: m
duration: 1.0
controller:
  type: geometric
  rate: 1000
trajectory:
  type: setpoints
  points:
    - {t: 0.0, position: [0, 0, 1], rpy: [0, 0, 0]}
environment:
  gravity: down
