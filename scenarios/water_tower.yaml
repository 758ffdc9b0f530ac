# Water tower contact inspection (the paper's first flight). The tank of meshes/water_tower.glb
# (docs/meshes.md: radius 1.5 m, wall z 4..7 m, a hemispherical dome of radius 1.5 m on top, its
# centre at z = 7 m) stands at the origin. The tool (a rod along x_B, tip sphere r = 0.01 m at
# x_B = 0.45 m) is flown onto the wall at z = 5 m, pressed on it at F = 5 N (pressing feed-forward,
# docs/control.md "Pressing"), slid up the wall and over the dome to 30 deg latitude while the
# vehicle pitches to keep the tool along the inward normal (surface_normal: the cylinder on the
# wall, the dome's sphere above it), turned about the tool axis at the top, slid back down, released
# and withdrawn. The position reference is on the surface: tip touching, the centre of mass
# 1.5 + 0.46 = 1.96 m from the axis (wall) or from the dome's centre (dome). Design, metrics and
# figures: docs/flights.md.
name: water_tower
description: Tool pressed at 5 N on the water tank, slid up the wall and over the dome, turned about the tool axis, slid back, withdrawn
duration: 47.0
vehicle:
  file: vehicles/morpheus.yaml
  tool: {enabled: true}
initial_state:
  position: [-3.464101615138, -2.0, 5.0]
  rpy: [0.0, 0.0, 0.5235987755982988]
controller:
  type: geometric
  rate: 1000
  gains: {kp: 60.0, kv: 60.0, kR: 16.0, kw: 1.5}
trajectory:
  type: segments
  start: {position: [-3.464101615138, -2.0, 5.0], rpy: [0.0, 0.0, 0.5235987755982988]}
  press_ramp: 0.5
  segments:
    # 0-4 s approach, level, to a 4 cm standoff
    - type: waypoints
      points: [{t: 4.0, position: [-1.732050807569, -1.0, 5.0]}]
    # 4-6 s touch: the tip onto the wall
    - type: waypoints
      points: [{t: 2.0, position: [-1.697409791417, -0.98, 5.0]}]
      attitude: &wall {type: surface_normal, surface: {type: cylinder, centre: [0, 0, 0], axis: [0, 0, 1], radius: 1.5}}
    # 6-7 s press in (the force ramps up over 0.5 s); the contact phase is 6-42 s
    - type: pause
      duration: 1.0
      attitude: *wall
      press: 5.0
    # 7-12 s ascend the wall to its top (z = 7 m)
    - type: waypoints
      points: [{t: 5.0, position: [-1.697409791417, -0.98, 7.0]}]
      attitude: *wall
      press: 5.0
    # 12-22 s over the dome to 30 deg latitude: an arc about the dome's centre, pitching 30 deg (slowly:
    # the dome's facets, 5.625 deg bands 1.8 mm inside the sphere, kick the pressed tip at each ring)
    - type: helix
      centre: [0, 0, 7.0]
      axis: [0.5, -0.8660254037844386, 0]
      radius: 1.96
      turns: -0.08333333333333333
      start_angle: 3.141592653589793
      duration: 10.0
      attitude: {type: surface_normal, surface: {type: sphere, centre: [0, 0, 7.0], radius: 1.5}}
      press: 5.0
    # 22-26 s turn 0.6 rad about the tool axis
    - type: pause
      duration: 4.0
      attitude: {type: surface_normal, surface: {type: sphere, centre: [0, 0, 7.0], radius: 1.5},
                 yaw: {from: 0.0, to: 0.6}}
      press: 5.0
    # 26-36 s back down the dome
    - type: helix
      centre: [0, 0, 7.0]
      axis: [0.5, -0.8660254037844386, 0]
      radius: 1.96
      turns: 0.08333333333333333
      start_angle: 2.6179938779914944
      duration: 10.0
      attitude: {type: surface_normal, surface: {type: sphere, centre: [0, 0, 7.0], radius: 1.5}, yaw: 0.6}
      press: 5.0
    # 36-41 s down the wall
    - type: waypoints
      points: [{t: 5.0, position: [-1.697409791417, -0.98, 5.0]}]
      attitude: &wall_yawed {type: surface_normal, surface: {type: cylinder, centre: [0, 0, 0], axis: [0, 0, 1], radius: 1.5},
                             yaw: 0.6}
      press: 5.0
    # 41-42 s release (the force ramps down over 0.5 s)
    - type: pause
      duration: 1.0
      attitude: *wall_yawed
      press: 5.0
    # 42-46 s withdraw, levelling
    - type: waypoints
      points: [{t: 4.0, position: [-3.464101615138, -2.0, 5.0]}]
      attitude: {type: interpolate, rpy: [0, 0, 0.5235987755982988]}
# In contact, CVODE Adams (the default) takes 4.1 internal steps per tick, with 42193 error-test
# failures over the flight. ARKODE's explicit Dormand-Prince takes 1.45 (continuing across ticks,
# 9.1 right-hand sides per tick). It is faster here and closer to the RK4 reference (docs/flights.md,
# docs/world.md "Costs").
integrator:
  method: arkode_erk
world:
  meshes:
    - {file: ../meshes/water_tower.glb, name: tower}
output:
  log_rate: 50   # CSV rows and clearance samples (FCL against the tank's 3312 triangles)
expect:
  # Psi over the whole flight, at every control tick
  max_psi: {max: 0.0035}
  # no part other than the tool tip touches the tower (clearance at the log samples, the tip
  # excluded while in contact; tests/test_flights.cpp checks every tick)
  collisions: {max: 0}
  min_clearance: {min: 0.002, from: 6.5, to: 41.5}
  # the contact phase: the pressing segments, 6 to 42 s (the force ramps in over 6-6.5 s, out over 41.5-42 s)
  contact_fraction: {min: 0.95, from: 6.0, to: 42.0}
  # the force band while the full 5 N is commanded (after the ramp in, before the ramp out); a tick
  # out of contact counts as 0 N
  min_normal_force: {min: 4.0, from: 7.0, to: 41.0}
  max_normal_force: {max: 6.0, from: 7.0, to: 41.0}
  # position error while pressing (friction lag along the surface, mu F / kp = 2.5 cm sliding)
  max_ep: {max: 0.04, from: 7.0, to: 41.0}
