# expect: expected to <= duration
# at: expect_window_out_of_range.yaml:13:45
name: w
duration: 0.1
controller:
  type: open_loop
  schedule:
    - {t: 0.0, alpha: [0, 0, 0, 0], beta: [0, 0, 0, 0], omega: [600, 600, 600, 600]}
world:
  primitives:
    - {type: plane}
expect:
  min_clearance: {min: 0.1, from: 0.05, to: 0.5}
