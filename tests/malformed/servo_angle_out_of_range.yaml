# expect: 'controller.schedule[1].beta[2]': angle 2 rad is outside the servo range
# at: servo_angle_out_of_range.yaml:9:29
name: m
duration: 1.0
controller:
  type: open_loop
  schedule:
    - {t: 0.0, alpha: [0, 0, 0, 0], beta: [0, 0, 0, 0], omega: [600, 600, 600, 600]}
    - {t: 0.5, beta: [0, 0, 2.0, 0]}
