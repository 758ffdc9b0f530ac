# expect: expected 0 (automatic) or an order in [1, 5] for this method
# at: bad_integrator_max_order.yaml:11:14
name: m
duration: 1.0
controller:
  type: open_loop
  schedule:
    - {t: 0.0, alpha: [0, 0, 0, 0], beta: [0, 0, 0, 0], omega: [600, 600, 600, 600]}
integrator:
  method: cvode_bdf
  max_order: 6
