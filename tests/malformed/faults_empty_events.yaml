# expect: 'faults.events': expected a non-empty sequence
# at: faults_empty_events.yaml:13:11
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
  events: []
