# expect: 'seed': expected a decimal integer, got '0o17'
# at: integer_octal_seed.yaml:5:7
name: m
duration: 1.0
seed: 0o17
controller:
  type: open_loop
  schedule:
    - {t: 0.0, alpha: [0, 0, 0, 0], beta: [0, 0, 0, 0], omega: [600, 600, 600, 600]}
