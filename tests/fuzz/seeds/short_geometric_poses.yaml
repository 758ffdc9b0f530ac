# Fuzz seed (tools/fuzz.sh): short closed-loop run exercising most sections.
name: short_geometric_poses
description: short closed loop, quintic poses, BDF
duration: 0.2
seed: 3
vehicle: vehicles/morpheus.yaml
actuators:
  ideal: false
  servo: {response: second_order, natural_frequency: 40.0, damping: 0.7}
  rotor: {time_constant: 0.02}
environment:
  gravity: [0.0, 0.0, -9.81]
initial_state:
  position: [0.0, 0.0, 1.0]
  velocity: [0.1, 0.0, 0.0]
  quaternion: [1.0, 0.0, 0.0, 0.0]
  angular_velocity: [0.0, 0.1, 0.0]
controller:
  type: geometric
  rate: 1000
  gains: {kp: [12.0, 12.0, 14.0], kv: 8.0, kR: [1.5, 1.5, 1.0], kw: 0.5}
trajectory:
  type: poses
  points:
    - {t: 0.0, position: [0.0, 0.0, 1.0], rpy: [0.0, 0.0, 0.0]}
    - {t: 0.1, position: [0.1, 0.0, 1.0], quaternion: [0.9950041652780258, 0.0, 0.09983341664682815, 0.0]}
allocator:
  closed_form: false
  saturation: scale_wrench
  gimbal_lock: {hybrid: true, blend_start: 1.2, blend_full: 1.45, penalty: 1.0e4}
integrator:
  method: cvode_bdf
  rtol: 1.0e-8
  atol: 1.0e-8
  max_step: 0.0005
  max_steps: 2000
  continue_history: false
  reuse_initial_step: true
output:
  log_rate: 100
  csv: false
  dir: out/fuzz
expect:
  max_speed: {max: 5.0}
  final_ep: {max: 1.0}
  saturated_fraction: {max: 1.0, min: 0.0}
