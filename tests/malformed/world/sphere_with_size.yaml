# expect: a sphere has no 'size'
# at: sphere_with_size.yaml:11:39
name: w
duration: 0.1
controller:
  type: open_loop
  schedule:
    - {t: 0.0, alpha: [0, 0, 0, 0], beta: [0, 0, 0, 0], omega: [600, 600, 600, 600]}
world:
  primitives:
    - {type: sphere, radius: 1, size: [1, 1, 1]}
