# Conduit collision: a horizontal duct (1 m wide inside, floor at z = 0.5 m, ceiling at 1.5 m)
# turns up into a vertical shaft 0.8 m long in x and 0.5 m wide in y, narrower than the level vehicle (rotor discs
# reach |y| = 0.2 + 0.11 = 0.31 m). The vehicle flies level along the duct to under the shaft and
# climbs into it: a rotor disc strikes the shaft's wall, and the run stops with status
# `collision` (exit 1) naming the part and the wall. Built from box primitives (the conduit's
# shape, docs/meshes.md; the mesh itself can replace them).
name: conduit_collision
description: Level climb into a shaft too narrow for the vehicle; stops with status collision
duration: 10.0
vehicle: vehicles/morpheus.yaml
initial_state:
  position: [0.0, 0.0, 1.0]
controller:
  type: geometric
  rate: 1000
  gains: {kp: 30.0, kv: 16.0, kR: 1.5, kw: 0.5}
trajectory:
  type: poses
  points:
    - {t: 0.0, position: [0.0,  0.0, 1.0], rpy: [0.0, 0.0, 0.0]}
    - {t: 4.0, position: [3.25, 0.0, 1.0], rpy: [0.0, 0.0, 0.0]}   # under the shaft
    - {t: 8.0, position: [3.25, 0.0, 2.8], rpy: [0.0, 0.0, 0.0]}   # up into it, level
world:
  primitives:
    - {type: box, name: floor,        position: [2.0,   0.0,  0.45], size: [5.0,  1.2, 0.1]}
    - {type: box, name: ceiling_near, position: [1.175, 0.0,  1.55], size: [3.35, 1.2, 0.1]}
    - {type: box, name: ceiling_far,  position: [4.075, 0.0,  1.55], size: [0.85, 1.2, 0.1]}
    - {type: box, name: wall_left,    position: [2.0,   0.55, 1.0],  size: [5.0,  0.1, 1.0]}
    - {type: box, name: wall_right,   position: [2.0,  -0.55, 1.0],  size: [5.0,  0.1, 1.0]}
    # the shaft: 0.8 m inside along x (the vehicle fits), 0.5 m along y (it does not)
    - {type: box, name: shaft_back,   position: [2.8,   0.0,  2.5],  size: [0.1,  0.7, 2.0]}
    - {type: box, name: shaft_front,  position: [3.7,   0.0,  2.5],  size: [0.1,  0.7, 2.0]}
    - {type: box, name: shaft_left,   position: [3.25,  0.3,  2.5],  size: [0.8,  0.1, 2.0]}
    - {type: box, name: shaft_right,  position: [3.25, -0.3,  2.5],  size: [0.8,  0.1, 2.0]}
  stop_on_collision: true
output:
  log_rate: 100
