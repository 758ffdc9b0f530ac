# expect: is not valid UTF-8
# at: encoding_latin1_output_dir.yaml:6:12
name: m
duration: 1.0
output:
  dir: out/été
controller:
  type: open_loop
  schedule:
    - {t: 0.0, alpha: [0, 0, 0, 0], beta: [0, 0, 0, 0], omega: [600, 600, 600, 600]}
