# expect: 'initial_state.position': duplicate key
# at: duplicate_nested_key.yaml:8:3
name: m
duration: 1.0
initial_state:
  position: [0, 0, 1]
  velocity: [0, 0, 0]
  position: [0, 0, 2]
controller:
  type: open_loop
  schedule:
    - {t: 0.0, alpha: [0, 0, 0, 0], beta: [0, 0, 0, 0], omega: [600, 600, 600, 600]}
