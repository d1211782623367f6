# The third obstacle overlaps the first; allow_overlap is not set.
name: bad
start: {x: 0.0, y: 5.0, theta: 0.0}
goal: {x: 10.0, y: 5.0}
obstacles:
  - {centre: [5, 6], radius: 0.5}
  - {centre: [5, 3], radius: 0.5}
  - {centre: [5.5, 6.4], radius: 0.4}
