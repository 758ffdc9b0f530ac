# A 178 degree attitude step from hover: the vehicle starts rolled 178 degrees from the desired
# (level) attitude, Psi(0) = (1 - cos 178 deg) = 1.9994, and must right itself while holding position.
name: flip
description: 178 degree attitude step from hover (Psi(0) = 1.9994)
duration: 10.0
vehicle: vehicles/morpheus.yaml
initial_state:
  position: [0.0, 0.0, 2.0]
  rpy: [3.106686068549171, 0.0, 0.0]   # 178 deg roll
controller:
  type: geometric
  rate: 1000
  gains: {kp: 12.0, kv: 8.0, kR: 1.5, kw: 0.5}
trajectory:
  type: setpoints
  points:
    - {t: 0.0, position: [0.0, 0.0, 2.0], rpy: [0.0, 0.0, 0.0]}
output:
  log_rate: 100
expect:
  final_psi: {max: 1.0e-6}
  final_ep: {max: 0.01}
