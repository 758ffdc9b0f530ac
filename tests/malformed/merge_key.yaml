# expect: merge keys ('<<') are not supported
# at: merge_key.yaml:10:7
name: m
duration: 1.0
base: &arms {t: 0.0, alpha: [0, 0, 0, 0], beta: [0, 0, 0, 0]}
controller:
  type: open_loop
  schedule:
    - omega: [600, 600, 600, 600]
      <<: *arms
