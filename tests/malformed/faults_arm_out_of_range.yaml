# expect: 'faults.events[0].arm': expected an integer in [1, 4]
# at: faults_arm_out_of_range.yaml:14:37
name: m
duration: 1.0
controller:
  type: geometric
  rate: 1000
trajectory:
  type: setpoints
  points:
    - {t: 0.0, position: [0, 0, 1], rpy: [0, 0, 0]}
faults:
  events:
    - {t: 0.5, type: arm_lost, arm: 5}
