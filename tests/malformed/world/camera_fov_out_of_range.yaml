# expect: (0, pi) rad
# at: camera_fov_out_of_range.yaml:10:33
name: w
duration: 0.1
controller:
  type: open_loop
  schedule:
    - {t: 0.0, alpha: [0, 0, 0, 0], beta: [0, 0, 0, 0], omega: [600, 600, 600, 600]}
vehicle:
  camera: {enabled: true, hfov: 3.2}
camera:
  target: [5, 0, 1]
