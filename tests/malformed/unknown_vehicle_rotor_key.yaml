# expect: 'rotor.speed_maxx': unknown key (did you mean 'speed_max'?)
# at: vehicles/unknown_rotor_key.yaml:6:3
name: m
duration: 1.0
vehicle: vehicles/unknown_rotor_key.yaml
controller:
  type: open_loop
  schedule:
    - {t: 0.0, alpha: [0, 0, 0, 0], beta: [0, 0, 0, 0], omega: [600, 600, 600, 600]}
