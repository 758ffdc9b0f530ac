# expect: 'faults.events[0].factor': unknown key
# at: faults_factor_on_dead_rotor.yaml:14:56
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
    - {t: 0.5, type: rotor_dead, arm: 1, rotor: upper, factor: 0.5}
