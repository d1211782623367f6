# The start's centre is outside the obstacle, but the robot's footprint is not.
name: bad
start: {x: 5.0, y: 5.6}
goal: {x: 10.0, y: 5.0}
obstacles:
  - {centre: [5, 5], radius: 0.5}
