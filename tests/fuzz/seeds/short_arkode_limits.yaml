# Fuzz seed (tools/fuzz.sh): short open-loop run with ARKODE ERK and run limits.
name: short_arkode_limits
duration: 0.1
vehicle: vehicles/morpheus.yaml
initial_state:
  position: [0.0, 0.0, 1.0]
controller:
  type: open_loop
  rate: 1000
  interpolation: linear
  schedule:
    - {t: 0.0, alpha: [0, 0, 0, 0], beta: [0, 0, 0, 0], omega: [606.535, 606.535, 606.535, 606.535]}
    - {t: 0.05, alpha: [0.2, 0.2, -0.2, -0.2]}
integrator:
  method: arkode_erk
  rtol: 1.0e-8
  atol: 1.0e-8
  max_steps: 1000
limits:
  max_position: 100.0
  max_speed: 50.0
  max_rate: 100.0
  max_residual: 1000.0
output:
  log_rate: 100
