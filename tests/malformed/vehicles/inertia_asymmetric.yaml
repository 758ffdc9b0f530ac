# expect: 'inertia': the inertia is not symmetric   (used by ../inertia_asymmetric.yaml)
name: v
mass: 3.0
inertia: [[0.056, 0.001, 0.0],
          [0.0,   0.056, 0.0],
          [0.0,   0.0,   0.108]]
