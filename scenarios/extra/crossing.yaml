# A lone obstacle crossing the robot's path slowly (0.3 m/s, +y), its centre reaching
# the start-goal line at x = 5 after 10 s, as the robot (0.5 m/s) does. iapf-robust
# used to run ahead of it along +y and end `stuck` (docs/planners.md).
name: crossing
problem: Dynamic SAROG
description: "A lone obstacle crossing the path at 0.3 m/s, arriving as the robot does."
start: {x: 0.0, y: 5.0, theta: 0.0}
goal: {x: 10.0, y: 5.0}
obstacles:
  - {centre: [5, 2], radius: 0.5, velocity: [0, 0.3]}
robot: diffbot
