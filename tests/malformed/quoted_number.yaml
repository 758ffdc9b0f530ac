# expect: 'duration': expected a finite number, got the quoted string "1.5"
# at: quoted_number.yaml:4:11
name: m
duration: "1.5"
controller:
  type: open_loop
  schedule:
    - {t: 0.0, alpha: [0, 0, 0, 0], beta: [0, 0, 0, 0], omega: [600, 600, 600, 600]}
