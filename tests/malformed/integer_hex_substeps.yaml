# expect: 'integrator.substeps': expected a decimal integer, got '0x10'
# at: integer_hex_substeps.yaml:7:13
name: m
duration: 1.0
integrator:
  method: rk4
  substeps: 0x10
controller:
  type: open_loop
  schedule:
    - {t: 0.0, alpha: [0, 0, 0, 0], beta: [0, 0, 0, 0], omega: [600, 600, 600, 600]}
