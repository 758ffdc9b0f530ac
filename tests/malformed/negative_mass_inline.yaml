# expect: 'vehicle.mass': expected a number in [0.001, 10000] kg, got -3.0
# at: negative_mass_inline.yaml:7:9
name: m
duration: 1.0
vehicle:
  name: heavy
  mass: -3.0
controller:
  type: open_loop
  schedule:
    - {t: 0.0, alpha: [0, 0, 0, 0], beta: [0, 0, 0, 0], omega: [600, 600, 600, 600]}
