# expect: expected a number in (0, 1e6]
# at: mesh_negative_scale.yaml:11:42
name: w
duration: 0.1
controller:
  type: open_loop
  schedule:
    - {t: 0.0, alpha: [0, 0, 0, 0], beta: [0, 0, 0, 0], omega: [600, 600, 600, 600]}
world:
  meshes:
    - {file: meshes/nope.glb, scale: [1, -1, 1]}
