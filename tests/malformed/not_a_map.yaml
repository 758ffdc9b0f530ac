# expect: expected a scenario: a YAML map of sections
# at: not_a_map.yaml:3:1
- name: m
- duration: 1.0
