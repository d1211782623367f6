# start is a mapping with x, y, theta.
name: bad
start: [0.0, 5.0]
goal: {x: 10.0, y: 5.0}
