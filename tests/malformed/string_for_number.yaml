# expect: 'duration': expected a finite number, got 'abc'
# at: string_for_number.yaml:4:11
name: m
duration: abc
controller:
  type: open_loop
  schedule:
    - {t: 0.0, alpha: [0, 0, 0, 0], beta: [0, 0, 0, 0], omega: [600, 600, 600, 600]}
