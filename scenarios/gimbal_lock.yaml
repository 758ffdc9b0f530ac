# Gimbal lock: the vehicle is rolled 90 degrees so that gravity compensation lies along y_B
# (every arm at beta near -90 degrees), then yaw steps of 5 degrees about the body z axis. The
# hybrid allocation yaws by differential thrust along y_B and limits the alpha command rate near
# lock. Yawing about the horizontal z_B tilts y_B off vertical, so the steps also need a force
# along +x_B (m g sin psi), which alpha must turn to +90 degrees to give.
name: gimbal_lock
description: Rolled 90 degrees (thrust along y_B), then body-yaw steps
duration: 12.0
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
  points:   # R_d = R_x(90 deg) R_z(psi), psi = 0, 5, 10, 5 deg (about the body z axis)
    - {t: 0.0, position: [0.0, 0.0, 1.0], quaternion: [0.7071067811865476, 0.7071067811865476, -0.0, 0.0]}
    - {t: 3.0, position: [0.0, 0.0, 1.0], quaternion: [0.7064337722128922, 0.7064337722128922, -0.0308435645972319, 0.0308435645972319]}
    - {t: 6.0, position: [0.0, 0.0, 1.0], quaternion: [0.7044160264027587, 0.7044160264027587, -0.06162841671621935, 0.06162841671621935]}
    - {t: 9.0, position: [0.0, 0.0, 1.0], quaternion: [0.7064337722128922, 0.7064337722128922, -0.0308435645972319, 0.0308435645972319]}
allocator:
  gimbal_lock: {hybrid: true, blend_start: 1.2217304763960306, blend_full: 1.4835298641951802}
output:
  log_rate: 100
expect:
  final_theta: {max: 0.002}
  max_residual: {max: 1.0}
