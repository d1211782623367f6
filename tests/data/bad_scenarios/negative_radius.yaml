# Radii are positive.
name: bad
start: {x: 0.0, y: 5.0, theta: 0.0}
goal: {x: 10.0, y: 5.0}
obstacles:
  - {centre: [5, 7], radius: 0.5}
  - {centre: [5, 3], radius: -0.5}
