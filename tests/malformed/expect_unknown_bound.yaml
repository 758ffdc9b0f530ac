# expect: 'expect.max_ep.below': unknown key
# at: expect_unknown_bound.yaml:13:12
name: m
duration: 1.0
controller:
  type: geometric
  rate: 1000
trajectory:
  type: setpoints
  points:
    - {t: 0.0, position: [0, 0, 1], rpy: [0, 0, 0]}
expect:
  max_ep: {below: 0.1}
