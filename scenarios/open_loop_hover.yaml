# Open-loop hover and a gentle symmetric gimbal sweep (the actuators alone, no controller;
# the closed-loop default is hover.yaml). Rotor speed for hover: m g = 8 c_t W^2 -> W = sqrt(3.0 * 9.81 / 8e-5) = 606.535 rad/s.
name: open_loop_hover
description: Open-loop hover with a symmetric alpha sweep whose horizontal forces and torques cancel
duration: 5.0
vehicle: vehicles/morpheus.yaml
actuators:
  ideal: false
initial_state:
  position: [0.0, 0.0, 1.0]
controller:
  type: open_loop
  rate: 1000
  interpolation: linear
  schedule:
    - {t: 0.0, alpha: [0, 0, 0, 0], beta: [0, 0, 0, 0], omega: [606.535, 606.535, 606.535, 606.535]}
    - {t: 1.0, alpha: [0, 0, 0, 0]}
    - {t: 2.0, alpha: [0.2, 0.2, -0.2, -0.2]}
    - {t: 3.0, alpha: [0, 0, 0, 0]}
integrator:
  method: cvode_adams
output:
  log_rate: 100
expect:
  max_speed: {max: 0.5}
