# expect: expected a number in (0, 1] m
# at: tool_tip_radius_zero.yaml:10:37
name: w
duration: 0.1
controller:
  type: open_loop
  schedule:
    - {t: 0.0, alpha: [0, 0, 0, 0], beta: [0, 0, 0, 0], omega: [600, 600, 600, 600]}
vehicle:
  tool: {enabled: true, tip_radius: 0}
