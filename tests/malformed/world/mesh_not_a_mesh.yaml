# expect: world/meshes/not_a_mesh.glb'
# at: mesh_not_a_mesh.yaml:11:13
name: w
duration: 0.1
controller:
  type: open_loop
  schedule:
    - {t: 0.0, alpha: [0, 0, 0, 0], beta: [0, 0, 0, 0], omega: [600, 600, 600, 600]}
world:
  meshes:
    - file: meshes/not_a_mesh.glb
