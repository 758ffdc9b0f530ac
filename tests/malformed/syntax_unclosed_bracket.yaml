# expect: YAML syntax error: end of sequence flow not found
# at: syntax_unclosed_bracket.yaml:6:13 | syntax_unclosed_bracket.yaml:7:11
name: m
duration: 1.0
initial_state:
  position: [0.0, 0.0, 1.0
  velocity: [0.0, 0.0, 0.0]
controller:
  type: open_loop
  schedule:
    - {t: 0.0, alpha: [0, 0, 0, 0], beta: [0, 0, 0, 0], omega: [600, 600, 600, 600]}
