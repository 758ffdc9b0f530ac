# expect: 'descripton': unknown key (did you mean 'description'?)
# at: unknown_top_key.yaml:5:1
name: m
duration: 1.0
descripton: hover test
controller:
  type: open_loop
  schedule:
    - {t: 0.0, alpha: [0, 0, 0, 0], beta: [0, 0, 0, 0], omega: [600, 600, 600, 600]}
