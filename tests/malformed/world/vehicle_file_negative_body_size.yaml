# expect: expected a number in (0, 10] m
# at: vehicles/negative_body_size.yaml:3:20
name: w
duration: 0.1
controller:
  type: open_loop
  schedule:
    - {t: 0.0, alpha: [0, 0, 0, 0], beta: [0, 0, 0, 0], omega: [600, 600, 600, 600]}
vehicle: vehicles/negative_body_size.yaml
