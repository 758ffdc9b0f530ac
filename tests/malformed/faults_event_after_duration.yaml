# expect: 'faults.events[0].t': expected a time within the run
# at: faults_event_after_duration.yaml:14:11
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
    - {t: 2.0, type: arm_lost, arm: 1}
