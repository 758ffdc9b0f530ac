# Hover at 1 m; at 1 s arm 1's beta servo sticks at 0.3 rad (docs/faults.md). The arm's thrust
# can then only lie on a cone about y_B; the allocation refines (alpha_1, T_1) by a few
# Levenberg-Marquardt steps and re-solves the other arms. Set faults.detection.delay to 1e3 to
# fly without the workaround (the controller never learns of it).
name: fault_stuck_servo
description: Hover at 1 m, arm 1's beta servo stuck at 0.3 rad from 1 s; the cone allocation works around it
duration: 5.0
vehicle: vehicles/morpheus.yaml
initial_state:
  position: [0.0, 0.0, 1.0]
controller:
  type: geometric
  rate: 1000
  gains: {kp: 12.0, kv: 8.0, kR: 1.5, kw: 0.5}
trajectory:
  type: setpoints
  points:
    - {t: 0.0, position: [0.0, 0.0, 1.0], rpy: [0.0, 0.0, 0.0]}
faults:
  events:
    - {t: 1.0, type: servo_stuck, arm: 1, servo: beta, angle: 0.3}
output:
  log_rate: 100
expect:
  max_ep: {max: 0.05}
  final_ep: {max: 0.005}
  final_psi: {max: 1.0e-4}
