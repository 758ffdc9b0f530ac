# expect: 'faults.events[0].angle': expected an angle within the servo's range
# at: faults_stuck_angle_out_of_range.yaml:14:63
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
    - {t: 0.5, type: servo_stuck, arm: 1, servo: beta, angle: 2.0}
