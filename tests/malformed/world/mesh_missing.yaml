# expect: world/meshes/nope.glb'
# at: mesh_missing.yaml:11:14
name: w
duration: 0.1
controller:
  type: open_loop
  schedule:
    - {t: 0.0, alpha: [0, 0, 0, 0], beta: [0, 0, 0, 0], omega: [600, 600, 600, 600]}
world:
  meshes:
    - {file: meshes/nope.glb, name: tower}
