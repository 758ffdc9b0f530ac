# expect: expected a name of letters, digits
# at: name_with_slash.yaml:3:7
name: ../escape
duration: 1.0
controller:
  type: geometric
  rate: 1000
trajectory:
  type: setpoints
  points:
    - {t: 0.0, position: [0, 0, 1], rpy: [0, 0, 0]}
