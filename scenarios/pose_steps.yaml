# Pose steps: setpoint jumps in position and attitude, each held for 4 s.
name: pose_steps
description: Position and attitude setpoint steps, independently commanded
duration: 16.0
vehicle: vehicles/morpheus.yaml
initial_state:
  position: [0.0, 0.0, 1.0]
controller:
  type: geometric
  rate: 1000
  gains: {kp: 30.0, kv: 16.0, kR: 1.5, kw: 0.5}
trajectory:
  type: setpoints
  points:
    - {t: 0.0,  position: [0.0, 0.0, 1.0], rpy: [0.0, 0.0, 0.0]}
    - {t: 4.0,  position: [0.5, 0.0, 1.0], rpy: [0.0, 0.0, 0.0]}      # translate, stay level
    - {t: 8.0,  position: [0.5, 0.0, 1.0], rpy: [0.0, 0.5, 0.0]}      # pitch 29 deg in place
    - {t: 12.0, position: [0.0, 0.5, 1.5], rpy: [0.3, 0.0, 0.8]}      # both at once
output:
  log_rate: 100
expect:
  final_ep: {max: 0.002}
  final_theta: {max: 0.002}
