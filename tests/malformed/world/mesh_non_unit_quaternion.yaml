# expect: expected a unit quaternion
# at: mesh_non_unit_quaternion.yaml:11:47
name: w
duration: 0.1
controller:
  type: open_loop
  schedule:
    - {t: 0.0, alpha: [0, 0, 0, 0], beta: [0, 0, 0, 0], omega: [600, 600, 600, 600]}
world:
  primitives:
    - {type: sphere, radius: 0.5, quaternion: [1, 0.2, 0, 0]}
