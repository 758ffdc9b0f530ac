# expect: 'rotor.speed_maxx': unknown key (did you mean 'speed_max'?)   (used by ../unknown_vehicle_rotor_key.yaml)
name: v
mass: 3.0
rotor:
  thrust_coefficient: 1.0e-5
  speed_maxx: 900.0
