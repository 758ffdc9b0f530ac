# expect: 'controller.schedule[1].t': duplicate key
# at: duplicate_flow_key.yaml:9:37
name: m
duration: 1.0
controller:
  type: open_loop
  schedule:
    - {t: 0.0, alpha: [0, 0, 0, 0], beta: [0, 0, 0, 0], omega: [600, 600, 600, 600]}
    - {t: 0.5, alpha: [0, 0, 0, 0], t: 0.6}
