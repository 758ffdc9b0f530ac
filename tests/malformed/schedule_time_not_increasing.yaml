# expect: 'controller.schedule[2].t': times must increase strictly
# at: schedule_time_not_increasing.yaml:10:11
name: m
duration: 1.0
controller:
  type: open_loop
  schedule:
    - {t: 0.0, alpha: [0, 0, 0, 0], beta: [0, 0, 0, 0], omega: [600, 600, 600, 600]}
    - {t: 0.5, alpha: [0.1, 0.1, 0.1, 0.1]}
    - {t: 0.5, alpha: [0, 0, 0, 0]}
