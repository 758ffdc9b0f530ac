# expect: 'mass': expected a number in [0.001, 10000] kg, got 1e-320
# at: vehicles/subnormal_mass.yaml:3:7
name: m
duration: 1.0
vehicle: vehicles/subnormal_mass.yaml
controller:
  type: open_loop
  schedule:
    - {t: 0.0, alpha: [0, 0, 0, 0], beta: [0, 0, 0, 0], omega: [600, 600, 600, 600]}
