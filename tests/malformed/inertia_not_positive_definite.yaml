# expect: 'inertia': the inertia is not positive definite
# at: vehicles/inertia_not_pd.yaml:4:10
name: m
duration: 1.0
vehicle: vehicles/inertia_not_pd.yaml
controller:
  type: open_loop
  schedule:
    - {t: 0.0, alpha: [0, 0, 0, 0], beta: [0, 0, 0, 0], omega: [600, 600, 600, 600]}
