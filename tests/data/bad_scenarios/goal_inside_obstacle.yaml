# The goal lies inside the second obstacle.
name: bad
start: {x: 0.0, y: 5.0}
goal: {x: 8.0, y: 5.0}
obstacles:
  - {centre: [5, 5], radius: 0.5}
  - {centre: [8.3, 5.1], radius: 0.5}
