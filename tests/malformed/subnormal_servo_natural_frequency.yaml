# expect: 'actuators.servo.natural_frequency': expected a number in [0.001, 1e7] rad/s, got 4.9e-324
# at: subnormal_servo_natural_frequency.yaml:8:24
name: m
duration: 1.0
actuators:
  servo:
    response: second_order
    natural_frequency: 4.9e-324
controller:
  type: open_loop
  schedule:
    - {t: 0.0, alpha: [0, 0, 0, 0], beta: [0, 0, 0, 0], omega: [600, 600, 600, 600]}
