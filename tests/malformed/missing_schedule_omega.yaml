# expect: 'controller.schedule[0]': missing required key 'omega'
# at: missing_schedule_omega.yaml:8:7
name: m
duration: 1.0
controller:
  type: open_loop
  schedule:
    - {t: 0.0, alpha: [0, 0, 0, 0], beta: [0, 0, 0, 0]}
