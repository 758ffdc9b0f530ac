# expect: world/meshes/empty.obj'
# at: mesh_empty_file.yaml:11:13
name: w
duration: 0.1
controller:
  type: open_loop
  schedule:
    - {t: 0.0, alpha: [0, 0, 0, 0], beta: [0, 0, 0, 0], omega: [600, 600, 600, 600]}
world:
  meshes:
    - file: meshes/empty.obj
