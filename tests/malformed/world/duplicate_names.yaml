# expect: duplicate world object name 'wall'
# at: duplicate_names.yaml:12:27
name: w
duration: 0.1
controller:
  type: open_loop
  schedule:
    - {t: 0.0, alpha: [0, 0, 0, 0], beta: [0, 0, 0, 0], omega: [600, 600, 600, 600]}
world:
  primitives:
    - {type: box, name: wall, size: [0.1, 4, 3]}
    - {type: plane, name: wall}
