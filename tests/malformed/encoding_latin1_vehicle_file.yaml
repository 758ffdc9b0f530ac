# expect: is not valid UTF-8
# at: vehicles/latin1_name.yaml:2:10
name: m
duration: 1.0
vehicle: vehicles/latin1_name.yaml
controller:
  type: open_loop
  schedule:
    - {t: 0.0, alpha: [0, 0, 0, 0], beta: [0, 0, 0, 0], omega: [600, 600, 600, 600]}
