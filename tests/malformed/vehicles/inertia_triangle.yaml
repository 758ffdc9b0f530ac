# expect: violate the triangle inequality I1 + I2 >= I3   (used by ../inertia_triangle_inequality.yaml)
name: v
mass: 3.0
inertia: [0.01, 0.01, 0.1]
