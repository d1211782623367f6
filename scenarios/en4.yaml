# EN4 of the paper's Table 1 (SAROG+GNRON).
name: EN4
problem: SAROG+GNRON
description: "An obstacle on the robot-goal line, near the goal."
start: {x: 0.0, y: 5.0, theta: 0.0}
goal: {x: 10.0, y: 5.0}
obstacles:
  - {centre: [8.5, 5], radius: 0.5}
robot: diffbot
