# expect: 1: <spec>: the spec must be a YAML mapping (key: value lines), got list
- name: motor
- plant: {}
