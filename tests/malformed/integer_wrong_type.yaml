# expect: 'seed': expected an integer, got '1.5'
# at: integer_wrong_type.yaml:5:7
name: m
duration: 1.0
seed: 1.5
controller:
  type: open_loop
  schedule:
    - {t: 0.0, alpha: [0, 0, 0, 0], beta: [0, 0, 0, 0], omega: [600, 600, 600, 600]}
