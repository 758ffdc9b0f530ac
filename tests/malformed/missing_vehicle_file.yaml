# expect: vehicles/no_such_vehicle.yaml' does not exist or is not a file
# at: missing_vehicle_file.yaml:5:10
name: m
duration: 1.0
vehicle: vehicles/no_such_vehicle.yaml
controller:
  type: open_loop
  schedule:
    - {t: 0.0, alpha: [0, 0, 0, 0], beta: [0, 0, 0, 0], omega: [600, 600, 600, 600]}
