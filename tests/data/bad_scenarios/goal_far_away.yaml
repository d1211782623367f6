# Coordinates beyond 1e6 m are refused.
name: bad
start: {x: 0.0, y: 5.0}
goal: {x: 1.0e+300, y: 5.0}
