# expect: 'controller.schedule[0].omega[1]': rotor speed 1200 rad/s is outside [speed_min, speed_max]
# at: rotor_speed_above_max.yaml:8:70
name: m
duration: 1.0
controller:
  type: open_loop
  schedule:
    - {t: 0.0, alpha: [0, 0, 0, 0], beta: [0, 0, 0, 0], omega: [600, 1200, 600, 600]}
