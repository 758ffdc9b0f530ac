# expect: 'controller.rat': unknown key (did you mean 'rate'?)
# at: unknown_controller_key.yaml:7:3
name: m
duration: 1.0
controller:
  type: open_loop
  rat: 500
  schedule:
    - {t: 0.0, alpha: [0, 0, 0, 0], beta: [0, 0, 0, 0], omega: [600, 600, 600, 600]}
