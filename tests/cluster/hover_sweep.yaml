# The cluster tests' sweep (tests/cluster/): the hover scenario over a grid of two position gains
# and 5 seeded random draws of the mass and the rotor time constant each, 10 runs; run for 2 s
# (--set duration=2) the tightest final-error expectation fails on some runs and holds on others,
# so the sharded and unsharded summaries are compared on mixed statuses.
name: hover_sweep
description: Hover over position gains, mass and rotor time constant (cluster tests)
duration: 10.0
vehicle: ../../scenarios/vehicles/morpheus.yaml
initial_state:
  position: [0.0, 0.0, 1.0]
  rpy: [0.0, 0.0, 0.0]
controller:
  type: geometric
  rate: 1000
  gains: {kp: 12.0, kv: 8.0, kR: 1.5, kw: 0.5}
trajectory:
  type: setpoints
  points:
    - {t: 0.0, position: [0.0, 0.0, 1.0], rpy: [0.0, 0.0, 0.0]}
    - {t: 0.5, position: [0.1, 0.0, 1.0], rpy: [0.0, 0.0, 0.0]}
output:
  log_rate: 20
sweep:
  seed: 7
  count: 5
  parameters:
    controller.gains.kp: {values: [6.0, 12.0]}
    vehicle.mass: {uniform: [0.8, 1.2], scale: true}
    vehicle.rotor.time_constant: {log_uniform: [0.5, 2.0], scale: true}
expect:
  final_ep: {max: 0.002}
