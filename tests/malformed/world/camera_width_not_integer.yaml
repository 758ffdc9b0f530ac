# expect: integer
# at: camera_width_not_integer.yaml:10:34
name: w
duration: 0.1
controller:
  type: open_loop
  schedule:
    - {t: 0.0, alpha: [0, 0, 0, 0], beta: [0, 0, 0, 0], omega: [600, 600, 600, 600]}
vehicle:
  camera: {enabled: true, width: 640.5}
camera:
  target: [5, 0, 1]
