# expect: expected a number in (0, 1e6] m
# at: primitive_negative_radius.yaml:11:32
name: w
duration: 0.1
controller:
  type: open_loop
  schedule:
    - {t: 0.0, alpha: [0, 0, 0, 0], beta: [0, 0, 0, 0], omega: [600, 600, 600, 600]}
world:
  primitives:
    - {type: cylinder, radius: -0.2, length: 1}
