# expect: 'actuators.ideal': expected true or false, got 'yes'
# at: bool_wrong_type.yaml:6:10
name: m
duration: 1.0
actuators:
  ideal: yes
controller:
  type: open_loop
  schedule:
    - {t: 0.0, alpha: [0, 0, 0, 0], beta: [0, 0, 0, 0], omega: [600, 600, 600, 600]}
