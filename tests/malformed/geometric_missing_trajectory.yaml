# expect: missing required key 'trajectory'
# at: geometric_missing_trajectory.yaml:3:1
name: m
duration: 1.0
controller:
  type: geometric
  rate: 1000
