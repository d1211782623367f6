# EN1 of the paper's Table 1 (SAROG).
name: EN1
problem: SAROG
description: "Robot, obstacle and goal on one line."
start: {x: 0.0, y: 5.0, theta: 0.0}
goal: {x: 10.0, y: 5.0}
obstacles:
  - {centre: [5, 5], radius: 0.5}
robot: diffbot
