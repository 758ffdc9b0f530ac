# expect: 'initial_state.quaternion': expected a unit quaternion
# at: non_unit_quaternion.yaml:6:15
name: m
duration: 1.0
initial_state:
  quaternion: [1.0, 0.1, 0.0, 0.0]
controller:
  type: open_loop
  schedule:
    - {t: 0.0, alpha: [0, 0, 0, 0], beta: [0, 0, 0, 0], omega: [600, 600, 600, 600]}
