# expect: expected one of keep_torque, scale_wrench, got 'clip'
# at: allocator_bad_saturation.yaml:13:15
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
  saturation: clip
