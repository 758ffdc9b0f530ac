# expect: 'integrator.rtoll': unknown key (did you mean 'rtol'?)
# at: unknown_integrator_key.yaml:11:3
name: m
duration: 1.0
controller:
  type: open_loop
  schedule:
    - {t: 0.0, alpha: [0, 0, 0, 0], beta: [0, 0, 0, 0], omega: [600, 600, 600, 600]}
integrator:
  method: rk4
  rtoll: 1.0e-6
