# expect: YAML syntax error: end of sequence flow not found   (used by ../syntax_error_vehicle_file.yaml)
name: v
mass: 3.0
inertia: [0.056, 0.056, 0.108
rotor:
  speed_max: 1000.0
