# expect: expected
# at: primitive_rpy_two_numbers.yaml:13:12
name: w
duration: 0.1
controller:
  type: open_loop
  schedule:
    - {t: 0.0, alpha: [0, 0, 0, 0], beta: [0, 0, 0, 0], omega: [600, 600, 600, 600]}
world:
  primitives:
    - type: box
      size: [1, 1, 1]
      rpy: [0.1, 0.2]
