# Fuzz seed (tools/fuzz.sh): short open-loop run, step schedule, 8 rotor speeds, ideal actuators.
name: short_open_loop_step
duration: 0.1
actuators:
  ideal: true
initial_state:
  position: [0.0, 0.0, 1.0]
  rpy: [0.0, 0.1, 0.0]
controller:
  type: open_loop
  rate: 1000
  interpolation: step
  schedule:
    - {t: 0.0, alpha: [0, 0, 0, 0], beta: [0, 0, 0, 0], omega: [606, 606, 606, 606, 606, 606, 606, 606]}
    - {t: 0.02, omega: [610, 600, 610, 600, 610, 600, 610, 600]}
    - {t: 0.05, alpha: [0.2, 0.2, -0.2, -0.2], beta: [0.1, 0.1, 0.1, 0.1]}
integrator:
  method: cvode_adams
  continue_history: true
output:
  log_rate: 100
expect:
  min_pz: {min: 0.0}
  max_rate: {max: 10.0}
