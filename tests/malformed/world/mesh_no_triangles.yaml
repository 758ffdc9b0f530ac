# expect: world/meshes/points_only.obj'
# at: mesh_no_triangles.yaml:11:13
name: w
duration: 0.1
controller:
  type: open_loop
  schedule:
    - {t: 0.0, alpha: [0, 0, 0, 0], beta: [0, 0, 0, 0], omega: [600, 600, 600, 600]}
world:
  meshes:
    - file: meshes/points_only.obj
