# Hover at 5 m in a 5 m/s mean wind along +x with moderate Dryden turbulence (MIL-F-8785C
# low-altitude forms: w20 = 30 kt) and a 1-cosine gust of 3 m/s across the wind at t = 20 s
# (docs/wind.md). The vehicle's body drag is the box estimate of docs/wind.md (the built-in
# vehicle has none). A sweep over `seed` is a Monte Carlo of the turbulence.
name: gusty_hover
description: Hover in a 5 m/s mean wind with moderate turbulence and a 1-cosine gust
duration: 40.0
seed: 1
vehicle:
  file: vehicles/morpheus.yaml
  drag: {quadratic: [0.0294, 0.0294, 0.0551]}   # N/(m/s)^2, 1/2 rho C_d A, C_d = 1 (docs/wind.md)
initial_state:
  position: [0.0, 0.0, 5.0]
environment:
  wind:
    mean: [5.0, 0.0, 0.0]                        # m/s, W
    turbulence: {model: dryden, intensity: moderate}
    gusts:
      - {t: 20.0, amplitude: [0.0, 3.0, 0.0], length: 10.0}   # d_m = 10 m: 4 s at 5 m/s
controller:
  type: geometric
  rate: 1000
  gains: {kp: 12.0, kv: 8.0, kR: 1.5, kw: 0.5}
trajectory:
  type: setpoints
  points:
    - {t: 0.0, position: [0.0, 0.0, 5.0], rpy: [0.0, 0.0, 0.0]}
output:
  log_rate: 100
# Bounds from docs/wind.md "Hover in wind" (kp = 12 N/m, kv = 8 N s/m, m = 3 kg, ||G||_inf kp =
# 1.006): mean offset along the wind E[f_x] / kp = 0.083 m, fluctuation sd bound [0.081, 0.038,
# 0.019] m (0.092 m together), the gust's 0.26 N peak across the wind 0.022 m: max |e_p| <=
# 0.083 + 0.022 + 4.5 x 0.092 = 0.52 m; rms |e_p| <= 0.123 m in expectation, but a 40 s record
# holds only ~3 correlation times L_u / V = 7.3 s along the wind, hence twice that.
expect:
  max_ep: {max: 0.55}
  rms_ep: {max: 0.25}
  max_psi: {max: 1.0e-3}
