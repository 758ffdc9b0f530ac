# MorphEUS default vehicle. Every number is SI; frames: body B (x forward, y left, z up),
# origin at the centre of mass. These are the built-in defaults of morpheus-sim (lib/morpheus/model/vehicle.hpp);
# where each number comes from is in docs/vehicle-parameters.md.
name: morpheus-default
mass: 3.0                      # kg
inertia: [[0.056, 0.0, 0.0],   # kg m^2 about the centre of mass, in B
          [0.0, 0.056, 0.0],
          [0.0, 0.0, 0.108]]
arm_positions:                 # m, gimbal centres p_BAi in B
  - [ 0.2,  0.2, 0.0]          # arm 1 (+lx, +ly)
  - [ 0.2, -0.2, 0.0]          # arm 2 (+lx, -ly)
  - [-0.2, -0.2, 0.0]          # arm 3 (-lx, -ly)
  - [-0.2,  0.2, 0.0]          # arm 4 (-lx, +ly)
rotor:                         # each of the 8 rotors (upper and lower of each arm)
  thrust_coefficient: 1.0e-5   # N/(rad/s)^2 -> 10 N per rotor, 20 N per arm at speed_max
  drag_coefficient: 1.6e-7     # N m/(rad/s)^2
  inertia: 2.5e-5              # kg m^2, propeller + motor bell about the spin axis
  speed_min: 0.0               # rad/s
  speed_max: 1000.0            # rad/s
  time_constant: 0.03          # s, first-order speed lag
servo:                         # each of the 8 servos
  alpha_min: -3.141592653589793  # rad, about the body y axis
  alpha_max: 3.141592653589793
  beta_min: -1.5707963267948966  # rad, about the rotated x axis
  beta_max: 1.5707963267948966
  rate_max: 10.0               # rad/s
  response: first_order        # first_order | second_order
  time_constant: 0.02          # s (first_order)
  natural_frequency: 50.0      # rad/s (second_order)
  damping: 0.8                 # - (second_order)
