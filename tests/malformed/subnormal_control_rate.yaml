# expect: 'controller.rate': expected a number in [0.001, 1e6] Hz, got 1e-310
# at: subnormal_control_rate.yaml:7:9
name: m
duration: 1.0
controller:
  type: open_loop
  rate: 1e-310
  schedule:
    - {t: 0.0, alpha: [0, 0, 0, 0], beta: [0, 0, 0, 0], omega: [600, 600, 600, 600]}
