# Typo in an inline robot spec.
name: bad
start: {x: 0.0, y: 5.0, theta: 0.0}
goal: {x: 10.0, y: 5.0}
obstacles:
  - {centre: [5, 5], radius: 0.5}
robot:
  foot_print_radius: 0.2
