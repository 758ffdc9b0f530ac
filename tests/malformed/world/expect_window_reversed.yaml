# expect: expected from < to
# at: expect_window_reversed.yaml:10:39
name: w
duration: 0.1
controller:
  type: open_loop
  schedule:
    - {t: 0.0, alpha: [0, 0, 0, 0], beta: [0, 0, 0, 0], omega: [600, 600, 600, 600]}
expect:
  max_speed: {max: 1, from: 0.08, to: 0.02}
