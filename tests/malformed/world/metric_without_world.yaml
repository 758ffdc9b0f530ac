# expect: needs a non-empty `world`
# at: metric_without_world.yaml:10:3
name: w
duration: 0.1
controller:
  type: open_loop
  schedule:
    - {t: 0.0, alpha: [0, 0, 0, 0], beta: [0, 0, 0, 0], omega: [600, 600, 600, 600]}
expect:
  min_clearance: {min: 0.1}
