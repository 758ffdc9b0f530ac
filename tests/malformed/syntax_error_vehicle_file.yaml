# expect: YAML syntax error: end of sequence flow not found
# at: vehicles/syntax_error.yaml:4:10 | vehicles/syntax_error.yaml:5:6
name: m
duration: 1.0
vehicle: vehicles/syntax_error.yaml
controller:
  type: open_loop
  schedule:
    - {t: 0.0, alpha: [0, 0, 0, 0], beta: [0, 0, 0, 0], omega: [600, 600, 600, 600]}
