# expect: 'initial_state.positon': unknown key (did you mean 'position'?)
# at: initial_state_unknown_key.yaml:13:3
name: m
duration: 1.0
controller:
  type: geometric
  rate: 1000
trajectory:
  type: setpoints
  points:
    - {t: 0.0, position: [0, 0, 1], rpy: [0, 0, 0]}
initial_state:
  positon: [0, 0, 1]
