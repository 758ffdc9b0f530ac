# expect: expected one of first_order, second_order, got 'third_order'
# at: actuators_servo_bad_response.yaml:13:21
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
  servo: {response: third_order}
