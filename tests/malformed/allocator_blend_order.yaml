# expect: expected 0 < blend_start < blend_full <= pi/2 rad
# at: allocator_blend_order.yaml:13:16
name: m
duration: 1.0
controller:
  type: geometric
  rate: 1000
trajectory:
  type: setpoints
  points:
    - {t: 0.0, position: [0, 0, 1], rpy: [0, 0, 0]}
allocator:
  gimbal_lock: {blend_start: 1.4, blend_full: 1.3}
