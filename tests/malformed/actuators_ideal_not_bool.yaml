# expect: 'actuators.ideal': expected true or false
# at: actuators_ideal_not_bool.yaml:13:10
name: m
duration: 1.0
controller:
  type: geometric
  rate: 1000
trajectory:
  type: setpoints
  points:
    - {t: 0.0, position: [0, 0, 1], rpy: [0, 0, 0]}
actuators:
  ideal: 1
