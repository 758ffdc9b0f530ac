# expect: violate the triangle inequality I1 + I2 >= I3
# at: vehicles/inertia_triangle.yaml:4:10
name: m
duration: 1.0
vehicle: vehicles/inertia_triangle.yaml
controller:
  type: open_loop
  schedule:
    - {t: 0.0, alpha: [0, 0, 0, 0], beta: [0, 0, 0, 0], omega: [600, 600, 600, 600]}
