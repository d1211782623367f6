# NaN is not a coordinate.
name: bad
start: {x: .nan, y: 5.0}
goal: {x: 10.0, y: 5.0}
