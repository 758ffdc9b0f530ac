# expect: 'controller.schedule': applies to controller.type: open_loop only
# at: geometric_with_schedule.yaml:8:13
name: m
duration: 1.0
controller:
  type: geometric
  rate: 1000
  schedule: []
trajectory:
  type: setpoints
  points:
    - {t: 0.0, position: [0, 0, 1], rpy: [0, 0, 0]}
