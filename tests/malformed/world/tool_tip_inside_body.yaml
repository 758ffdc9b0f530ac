# expect: reaches into the body box
# at: tool_tip_inside_body.yaml:10:3
name: w
duration: 0.1
controller:
  type: open_loop
  schedule:
    - {t: 0.0, alpha: [0, 0, 0, 0], beta: [0, 0, 0, 0], omega: [600, 600, 600, 600]}
vehicle:
  tool: {enabled: true, tip: [0.1, 0, 0]}
