# expect: missing required key 'controller'
# at: missing_controller.yaml:3:1
name: m
duration: 1.0
initial_state:
  position: [0, 0, 1]
