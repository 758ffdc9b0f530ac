# expect: a tab in the indentation
# at: tab_indentation.yaml:6:1
name: m
duration: 1.0
controller:
	type: open_loop
  schedule:
    - {t: 0.0, alpha: [0, 0, 0, 0], beta: [0, 0, 0, 0], omega: [600, 600, 600, 600]}
