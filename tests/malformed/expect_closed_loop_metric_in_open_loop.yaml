# expect: this metric needs controller.type: geometric
# at: expect_closed_loop_metric_in_open_loop.yaml:10:3
name: m
duration: 1.0
controller:
  type: open_loop
  schedule:
    - {t: 0.0, alpha: [0, 0, 0, 0], beta: [0, 0, 0, 0], omega: [600, 600, 600, 600]}
expect:
  max_psi: {max: 0.1}
