# expect: a tab in the indentation
# at: tab_indentation_nested.yaml:8:2
name: m
duration: 1.0
integrator:
  method: rk4
  rtol: 1e-8
 	 substeps: 4
controller:
  type: open_loop
  schedule:
    - {t: 0.0, alpha: [0, 0, 0, 0], beta: [0, 0, 0, 0], omega: [600, 600, 600, 600]}
