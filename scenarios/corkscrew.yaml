# The corkscrew (the paper's third flight): a helix of two turns around the lamp post of
# meshes/lamp_post.glb (docs/meshes.md: post radius 0.1 m up to z = 4 m, lamp head r 0.3 m above),
# with the body camera (p_BC = [0.15, 0, 0], optical axis x_B, image up z_B) locked on the post's
# area centroid (0, 0, 2.357583) m throughout: look_at on the approach, the helix and the withdrawal.
# The camera sits on its own optical axis through the centre of mass, so pointing x_B at the target
# from the centre of mass points the camera at it. Design, metrics and figures: docs/flights.md.
name: corkscrew
description: Two helical turns around the lamp post, climbing 2 m, with the camera locked on it
duration: 33.0
vehicle:
  file: vehicles/morpheus.yaml
  camera: {enabled: true}
initial_state:
  position: [4.0, 0.0, 1.0]
  rpy: [0.0, -0.327196770281861, 3.141592653589793]   # the camera on the target: yaw 180 deg, pitch up 18.7 deg
controller:
  type: geometric
  rate: 1000
  gains: {kp: 12.0, kv: 8.0, kR: 4.0, kw: 1.0}
trajectory:
  type: segments
  start: {position: [4.0, 0.0, 1.0], rpy: [0.0, -0.327196770281861, 3.141592653589793]}
  segments:
    # 0-4 s approach to the helix's start, 1.5 m from the post's axis
    - type: waypoints
      points: [{t: 4.0, position: [1.5, 0.0, 1.0]}]
      attitude: &look {type: look_at, target: [0.0, 0.0, 2.357583]}
    # 4-28 s two turns counter-clockwise, radius 1.5 m, rising 1 m per turn
    - type: helix
      centre: [0.0, 0.0, 1.0]
      axis: [0.0, 0.0, 1.0]
      radius: 1.5
      pitch: 1.0
      turns: 2
      start_angle: 0.0
      duration: 24.0
      attitude: *look
    # 28-32 s withdraw outward
    - type: waypoints
      points: [{t: 4.0, position: [4.0, 0.0, 3.0]}]
      attitude: *look
    - type: pause
      duration: 1.0
      attitude: *look
world:
  meshes:
    - {file: ../meshes/lamp_post.glb, name: lamp_post}
camera:
  target: {mesh: lamp_post}
output:
  log_rate: 20   # CSV rows and clearance samples (FCL, the run's main cost); camera metrics at every tick
expect:
  max_cam_err: {max: 0.017453292519943295}   # 1 deg, at every control tick
  in_view_fraction: {min: 1.0}
  collisions: {max: 0}
  min_clearance: {min: 0.5}
