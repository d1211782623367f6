# The start lies inside the obstacle.
name: bad
start: {x: 5.2, y: 5.0}
goal: {x: 10.0, y: 5.0}
obstacles:
  - {centre: [5, 5], radius: 0.5}
