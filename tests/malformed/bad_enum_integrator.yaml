# expect: got 'cvode_adam' (did you mean 'cvode_adams'?)
# at: bad_enum_integrator.yaml:10:11
name: m
duration: 1.0
controller:
  type: open_loop
  schedule:
    - {t: 0.0, alpha: [0, 0, 0, 0], beta: [0, 0, 0, 0], omega: [600, 600, 600, 600]}
integrator:
  method: cvode_adam
