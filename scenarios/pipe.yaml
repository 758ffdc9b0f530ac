# The narrow conduit (the paper's second flight). meshes/conduit.glb (docs/meshes.md) is a duct:
# a horizontal run x 0..3 m, y +-0.5 m, z 0..1 m, turning up at its far end into a vertical shaft
# x 2.55..3.00 m, y +-0.45 m, z 1..3 m, open at the top. Level, the vehicle is 0.62 m across its
# rotor discs and cannot pass the 0.45 m shaft at any yaw. So it flies level into the run, pitches
# 90 deg (on edge: the rotor discs horizontal, the vehicle 0.22 m deep in x and 0.62 m wide in y,
# 0.115 m and 0.14 m per side in the shaft), moves under the shaft, climbs out of the top and levels
# again above it. The same path flown level,
#   morpheus-sim scenarios/pipe.yaml --set 'trajectory.segments.1.attitude.rpy=[0, 0, 0]'
# ends in a collision (exit 1): a rotor disc strikes the run's end wall under the shaft.
# Design, metrics and figures: docs/flights.md.
name: pipe
description: Into the conduit level, pitched 90 deg on edge through the vertical shaft, out at the top
duration: 20.0
vehicle: vehicles/morpheus.yaml
initial_state:
  position: [-1.0, 0.0, 0.5]
controller:
  type: geometric
  rate: 1000
  gains: {kp: 30.0, kv: 16.0, kR: 4.0, kw: 1.0}
trajectory:
  type: segments
  start: {position: [-1.0, 0.0, 0.5]}
  segments:
    # 0-6 s level into the run, on its axis (0.19 m per side in y, 0.45 m above and below)
    - type: waypoints
      points: [{t: 6.0, position: [2.3, 0.0, 0.5]}]
    # 6-9 s pitch 90 deg on the spot (the vehicle spans 0.33 m from its centre as it turns: x <= 2.63,
    # z 0.17..0.83)
    - type: pause
      duration: 3.0
      attitude: {type: interpolate, rpy: [0.0, 1.5707963267948966, 0.0]}
    # 9-11 s on edge, under the shaft's centre line (x = 2.775 m)
    - type: waypoints
      points: [{t: 2.0, position: [2.775, 0.0, 0.5]}]
    # 11-16 s up the shaft and out of its top (z = 3 m): the lowest part 0.315 m below the centre
    - type: waypoints
      points: [{t: 5.0, position: [2.775, 0.0, 3.7]}]
    # 16-19 s level again above the conduit
    - type: pause
      duration: 3.0
      attitude: {type: interpolate, rpy: [0.0, 0.0, 0.0]}
world:
  meshes:
    - {file: ../meshes/conduit.glb, name: conduit}
  stop_on_collision: true
output:
  log_rate: 50   # CSV rows and clearance samples (tests/test_flights.cpp checks every tick)
expect:
  collisions: {max: 0}
  min_clearance: {min: 0.05}
  max_ep: {max: 0.05}
