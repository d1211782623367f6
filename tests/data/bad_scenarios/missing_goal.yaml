# The goal is required.
name: bad
start: {x: 0.0, y: 5.0}
obstacles:
  - {centre: [5, 5], radius: 0.5}
