# expect: 'environment.gravity': expected a sequence of 3 finite numbers, got a sequence of 2
# at: list_wrong_length.yaml:6:12
name: m
duration: 1.0
environment:
  gravity: [0.0, -9.81]
controller:
  type: open_loop
  schedule:
    - {t: 0.0, alpha: [0, 0, 0, 0], beta: [0, 0, 0, 0], omega: [600, 600, 600, 600]}
