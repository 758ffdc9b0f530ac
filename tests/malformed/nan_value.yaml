# expect: 'duration': expected a finite number, got '.nan'
# at: nan_value.yaml:4:11
name: m
duration: .nan
controller:
  type: open_loop
  schedule:
    - {t: 0.0, alpha: [0, 0, 0, 0], beta: [0, 0, 0, 0], omega: [600, 600, 600, 600]}
