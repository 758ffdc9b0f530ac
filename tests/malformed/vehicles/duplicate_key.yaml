# expect: 'mass': duplicate key   (used by ../duplicate_vehicle_file_key.yaml)
name: v
mass: 3.0
inertia: [0.056, 0.056, 0.108]
mass: 2.5
