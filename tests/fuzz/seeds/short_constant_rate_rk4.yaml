# Fuzz seed (tools/fuzz.sh): short closed-loop constant-rate run with RK4 and an inline vehicle.
name: short_constant_rate_rk4
duration: 0.1
vehicle:
  file: vehicles/morpheus.yaml
  mass: 3.2
  inertia: [0.06, 0.06, 0.11]
  rotor: {speed_max: 1100.0}
initial_state:
  position: [0.0, 0.0, 1.0]
  rpy: [1.5707963267948966, 0.0, 0.0]
controller:
  type: geometric
  rate: 500
trajectory:
  type: constant_rate
  rate: [0.0, 0.0, 0.5]
  points:
    - {t: 0.0, position: [0.0, 0.0, 1.0], rpy: [1.5707963267948966, 0.0, 0.0]}
integrator:
  method: rk4
  substeps: 4
output:
  log_rate: 50
