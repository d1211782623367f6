# EN2 of the paper's Table 1 (GNRON).
name: EN2
problem: GNRON
description: "An obstacle within the influence radius of the goal."
start: {x: 0.0, y: 5.0, theta: 0.0}
goal: {x: 10.0, y: 5.0}
obstacles:
  - {centre: [8.5, 5.5], radius: 0.5}
robot: diffbot
