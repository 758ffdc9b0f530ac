# expect: 'inertia': the inertia is not positive definite   (used by ../inertia_not_positive_definite.yaml)
name: v
mass: 3.0
inertia: [0.056, 0.056, -0.108]
