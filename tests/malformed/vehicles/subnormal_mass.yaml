# expect: 'mass': expected a number in [0.001, 10000] kg, got 1e-320   (used by ../subnormal_mass_file.yaml)
name: v
mass: 1e-320
