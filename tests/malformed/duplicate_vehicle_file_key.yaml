# expect: 'mass': duplicate key
# at: vehicles/duplicate_key.yaml:5:1
name: m
duration: 1.0
vehicle: vehicles/duplicate_key.yaml
controller:
  type: open_loop
  schedule:
    - {t: 0.0, alpha: [0, 0, 0, 0], beta: [0, 0, 0, 0], omega: [600, 600, 600, 600]}
