# expect: 'vehicle.rotor.time_constant': expected a number in [1e-9, 1000] s, got 1e-310
# at: subnormal_rotor_time_constant.yaml:7:20
name: m
duration: 1.0
vehicle:
  rotor:
    time_constant: 1e-310
controller:
  type: open_loop
  schedule:
    - {t: 0.0, alpha: [0, 0, 0, 0], beta: [0, 0, 0, 0], omega: [600, 600, 600, 600]}
