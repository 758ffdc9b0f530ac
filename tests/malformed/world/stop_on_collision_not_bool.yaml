# expect: bool
# at: stop_on_collision_not_bool.yaml:12:22
name: w
duration: 0.1
controller:
  type: open_loop
  schedule:
    - {t: 0.0, alpha: [0, 0, 0, 0], beta: [0, 0, 0, 0], omega: [600, 600, 600, 600]}
world:
  primitives:
    - {type: plane}
  stop_on_collision: maybe
