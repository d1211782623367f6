# Anchors and merge keys are refused, even harmless ones.
name: bad
origin: &origin {x: 0.0, y: 5.0}
start:
  <<: *origin
  theta: 0.0
goal: {x: 10.0, y: 5.0}
