# expect: needs the vehicle's camera
# at: camera_target_without_camera.yaml:10:3
name: w
duration: 0.1
controller:
  type: open_loop
  schedule:
    - {t: 0.0, alpha: [0, 0, 0, 0], beta: [0, 0, 0, 0], omega: [600, 600, 600, 600]}
camera:
  target: [5, 0, 1]
