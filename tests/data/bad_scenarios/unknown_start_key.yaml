# Typo in start: theat for theta.
name: bad
start: {x: 0.0, y: 5.0, theat: 0.0}
goal: {x: 10.0, y: 5.0}
