# EN3 of the paper's Table 1 (SSOD).
name: EN3
problem: SSOD
description: "Two obstacles placed symmetrically about the robot-goal line."
start: {x: 0.0, y: 5.0, theta: 0.0}
goal: {x: 10.0, y: 5.0}
obstacles:
  - {centre: [5, 6.5], radius: 0.5}
  - {centre: [5, 3.5], radius: 0.5}
robot: diffbot
