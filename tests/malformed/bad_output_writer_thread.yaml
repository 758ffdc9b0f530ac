# expect: expected one of auto, true, false, got 'yes please'
# at: bad_output_writer_thread.yaml:10:18
name: m
duration: 1.0
controller:
  type: open_loop
  schedule:
    - {t: 0.0, alpha: [0, 0, 0, 0], beta: [0, 0, 0, 0], omega: [600, 600, 600, 600]}
output:
  writer_thread: yes please
