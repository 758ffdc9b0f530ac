# expect: expected speed_min < speed_max   (used by ../rotor_speed_min_ge_max.yaml)
name: v
mass: 3.0
rotor:
  thrust_coefficient: 1.0e-5
  speed_min: 1000.0
  speed_max: 500.0
