# expect: 'initial_state.velocity[1]': expected a finite number, got '-.inf'
# at: inf_value.yaml:6:19
name: m
duration: 1.0
initial_state:
  velocity: [0.0, -.inf, 0.0]
controller:
  type: open_loop
  schedule:
    - {t: 0.0, alpha: [0, 0, 0, 0], beta: [0, 0, 0, 0], omega: [600, 600, 600, 600]}
