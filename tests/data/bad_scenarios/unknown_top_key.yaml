# Typo at the top level: obstacle for obstacles.
name: bad
start: {x: 0.0, y: 5.0, theta: 0.0}
goal: {x: 10.0, y: 5.0}
obstacle:
  - {centre: [5, 5], radius: 0.5}
