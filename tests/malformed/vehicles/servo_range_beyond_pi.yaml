# expect: the servo range must lie within [-pi, pi] rad   (used by ../servo_range_beyond_pi.yaml)
name: v
mass: 3.0
servo:
  alpha_min: -3.0
  alpha_max: 4.0
