# Latin-1 bytes, not UTF-8.
name: café
start: {x: 0.0, y: 5.0}
goal: {x: 10.0, y: 5.0}
