# expect: 'output.log_rate': the log rate must divide the control rate (1000 Hz)
# at: log_rate_not_dividing.yaml:11:13
name: m
duration: 1.0
controller:
  type: open_loop
  schedule:
    - {t: 0.0, alpha: [0, 0, 0, 0], beta: [0, 0, 0, 0], omega: [600, 600, 600, 600]}
output:
  csv: true
  log_rate: 300
