# expect: 'inertia': the inertia is not symmetric
# at: vehicles/inertia_asymmetric.yaml:4:10
name: m
duration: 1.0
vehicle: vehicles/inertia_asymmetric.yaml
controller:
  type: open_loop
  schedule:
    - {t: 0.0, alpha: [0, 0, 0, 0], beta: [0, 0, 0, 0], omega: [600, 600, 600, 600]}
