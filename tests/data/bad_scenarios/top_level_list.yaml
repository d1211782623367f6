# A list, not a mapping.
- name: bad
- start: {x: 0.0, y: 5.0}
