# Hover at 1 m, then arm 2 (both rotors) is lost at 1 s, detected at once (docs/faults.md). The
# remaining three arms still have rank 6: full 6-DoF control inside the smaller envelope (60 N
# of thrust for 29.4 N of weight). Mass and inertia are unchanged (a propulsion loss).
name: fault_arm_loss
description: Hover at 1 m, arm 2 lost at 1 s; full 6-DoF control on three arms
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
    - {t: 1.0, type: arm_lost, arm: 2}
output:
  log_rate: 100
expect:
  max_ep: {max: 0.05}
  final_ep: {max: 0.005}
  final_psi: {max: 1.0e-4}
