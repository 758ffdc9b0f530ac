# Hover at 1 m; arm 1 lost at 1 s and arm 3 (diagonal) at 2 s (docs/faults.md). Two arms left:
# rank 5, the torque about the line through arms 2 and 4 is out of reach. The allocation keeps
# the force (position) first, then the tilt torques it can, then yaw, and says so on stderr and
# in summary.json (`faults.mode`). The vehicle keeps its position; the attitude about that line
# is no longer controlled.
name: fault_two_arms
description: Hover at 1 m, arms 1 and 3 lost (1 s, 2 s); degraded mode, position kept
duration: 4.0
vehicle: vehicles/morpheus.yaml
initial_state:
  position: [0.0, 0.0, 1.0]
controller:
  type: geometric
  rate: 1000
  gains: {kp: 12.0, kv: 8.0, kR: 1.5, kw: 0.5}
trajectory:
  type: setpoints
  points:
    - {t: 0.0, position: [0.0, 0.0, 1.0], rpy: [0.0, 0.0, 0.0]}
faults:
  events:
    - {t: 1.0, type: arm_lost, arm: 1}
    - {t: 2.0, type: arm_lost, arm: 3}
output:
  log_rate: 100
expect:
  max_ep: {max: 0.5}
