# Hover at 1 m while single rotors fail in three different arms (docs/faults.md): arm 1's upper
# motor at 1 s, arm 2's lower at 2.5 s, arm 3's upper at 4 s, each detected 20 ms later. The
# fault-aware allocation re-derives the map over the remaining rotors and cancels each lone
# rotor's drag torque (-s kappa t_i along its thrust axis); the vehicle keeps its pose.
name: fault_rotor
description: Hover at 1 m, single-rotor failures in arms 1, 2 and 3 (1 s, 2.5 s, 4 s), detected after 20 ms
duration: 6.0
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
  detection: {delay: 0.02}
  events:
    - {t: 1.0, type: rotor_dead, arm: 1, rotor: upper}
    - {t: 2.5, type: rotor_dead, arm: 2, rotor: lower}
    - {t: 4.0, type: rotor_dead, arm: 3, rotor: upper}
output:
  log_rate: 100
expect:
  max_ep: {max: 0.05}
  final_ep: {max: 0.005}
  final_psi: {max: 1.0e-4}
