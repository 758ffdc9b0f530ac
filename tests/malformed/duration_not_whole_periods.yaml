# expect: 'duration': the duration must be a whole number of control periods
# at: duration_not_whole_periods.yaml:4:11
name: m
duration: 1.0005
controller:
  type: open_loop
  schedule:
    - {t: 0.0, alpha: [0, 0, 0, 0], beta: [0, 0, 0, 0], omega: [600, 600, 600, 600]}
