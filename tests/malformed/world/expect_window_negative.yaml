# expect: expected from >= 0
# at: expect_window_negative.yaml:10:26
name: w
duration: 0.1
controller:
  type: open_loop
  schedule:
    - {t: 0.0, alpha: [0, 0, 0, 0], beta: [0, 0, 0, 0], omega: [600, 600, 600, 600]}
expect:
  max_pz: {max: 1, from: -1}
