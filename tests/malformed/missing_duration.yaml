# expect: missing required key 'duration'
# at: missing_duration.yaml:3:1
name: m
controller:
  type: open_loop
  schedule:
    - {t: 0.0, alpha: [0, 0, 0, 0], beta: [0, 0, 0, 0], omega: [600, 600, 600, 600]}
