# Upside-down hover (roll pi), default actuators, 1 cm off the setpoint along x. Every arm's
# thrust points along -z_B, at the seam where alpha = +-pi meet (docs/control.md, "The alpha
# seam"): arms 1, 3 sit at alpha = +pi (t_x >= 0), arms 2, 4 at -pi (t_x <= 0), and the
# allocation redistributes any force along x_B among them. The error system (kp = 12, kv = 8,
# m = 3 kg: w_n = 2 rad/s, zeta = 0.67) starts at rest, so |e_p| stays below its 1 cm start
# (10 % allowed for the actuator lags) and has decayed to ~2e-6 m at 6 s.
name: inverted_hover
description: Upside-down hover 1 cm off along x (the alpha seam)
duration: 6.0
vehicle: vehicles/morpheus.yaml
initial_state:
  position: [0.01, 0.0, 1.0]
  rpy: [3.141592653589793, 0.0, 0.0]
controller:
  type: geometric
  rate: 1000
  gains: {kp: 12.0, kv: 8.0, kR: 1.5, kw: 0.5}
trajectory:
  type: setpoints
  points:
    - {t: 0.0, position: [0.0, 0.0, 1.0], rpy: [3.141592653589793, 0.0, 0.0]}
output:
  log_rate: 100
expect:
  max_ep: {max: 0.011}
  final_ep: {max: 2.0e-5}
  max_residual: {max: 1.0e-6}
