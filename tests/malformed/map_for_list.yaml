# expect: 'initial_state.position': expected a sequence of 3 finite numbers, got a map
# at: map_for_list.yaml:6:13
name: m
duration: 1.0
initial_state:
  position: {x: 0, y: 0, z: 1}
controller:
  type: open_loop
  schedule:
    - {t: 0.0, alpha: [0, 0, 0, 0], beta: [0, 0, 0, 0], omega: [600, 600, 600, 600]}
