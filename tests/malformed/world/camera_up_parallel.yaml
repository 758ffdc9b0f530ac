# expect: not parallel to the optical axis
# at: camera_up_parallel.yaml:12:9
name: w
duration: 0.1
controller:
  type: open_loop
  schedule:
    - {t: 0.0, alpha: [0, 0, 0, 0], beta: [0, 0, 0, 0], omega: [600, 600, 600, 600]}
vehicle:
  camera:
    enabled: true
    up: [2, 0, 0]
camera:
  target: [5, 0, 1]
