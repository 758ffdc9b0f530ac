# expect: 'seed': expected an integer in [0, 18446744073709551615], got '18446744073709551616'
# at: integer_seed_too_large.yaml:5:7
name: m
duration: 1.0
seed: 18446744073709551616
controller:
  type: open_loop
  schedule:
    - {t: 0.0, alpha: [0, 0, 0, 0], beta: [0, 0, 0, 0], omega: [600, 600, 600, 600]}
