# expect: is not valid UTF-8
# at: encoding_latin1_description.yaml:4:17
name: m
description: café test
duration: 1.0
controller:
  type: open_loop
  schedule:
    - {t: 0.0, alpha: [0, 0, 0, 0], beta: [0, 0, 0, 0], omega: [600, 600, 600, 600]}
