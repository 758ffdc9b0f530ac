# expect: expected a number in (0, 1e9]
# at: tool_negative_stiffness.yaml:12:16
name: w
duration: 0.1
controller:
  type: open_loop
  schedule:
    - {t: 0.0, alpha: [0, 0, 0, 0], beta: [0, 0, 0, 0], omega: [600, 600, 600, 600]}
vehicle:
  tool:
    enabled: true
    stiffness: -100
