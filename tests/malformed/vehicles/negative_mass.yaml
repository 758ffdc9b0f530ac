# expect: 'mass': expected a number in [0.001, 10000] kg, got -3.0   (used by ../negative_mass_file.yaml)
name: v
mass: -3.0
inertia: [0.056, 0.056, 0.108]
