# expect: no mesh named 'tank'
# at: camera_target_unknown_mesh.yaml:14:18
name: w
duration: 0.1
controller:
  type: open_loop
  schedule:
    - {t: 0.0, alpha: [0, 0, 0, 0], beta: [0, 0, 0, 0], omega: [600, 600, 600, 600]}
vehicle: {camera: {enabled: true}}
world:
  primitives:
    - {type: sphere, name: ball, radius: 0.5, position: [3, 0, 1]}
camera:
  target: {mesh: tank}
