# expect: 'controller.schedule[0].t': the first point must be at t = 0
# at: schedule_first_not_zero.yaml:8:11
name: m
duration: 1.0
controller:
  type: open_loop
  schedule:
    - {t: 0.1, alpha: [0, 0, 0, 0], beta: [0, 0, 0, 0], omega: [600, 600, 600, 600]}
