# Fuzz seed (tools/fuzz.sh): short closed-loop run near gimbal lock, setpoint steps.
name: short_setpoints_lock
duration: 0.2
vehicle: vehicles/morpheus.yaml
initial_state:
  position: [0.0, 0.0, 1.0]
  rpy: [1.5707963267948966, 0.0, 0.0]
controller:
  type: geometric
  rate: 1000
  gains: {kp: 12.0, kv: 8.0, kR: 1.5, kw: 0.5}
trajectory:
  type: setpoints
  points:
    - {t: 0.0, position: [0.0, 0.0, 1.0], quaternion: [0.7071067811865476, 0.7071067811865476, -0.0, 0.0]}
    - {t: 0.1, position: [0.0, 0.0, 1.0], quaternion: [0.7064337722128922, 0.7064337722128922, -0.0308435645972319, 0.0308435645972319]}
allocator:
  saturation: keep_torque
output:
  log_rate: 100
expect:
  max_theta: {max: 1.0}
  max_residual: {max: 10.0}
