# EN5 of the paper's Table 1 (Dynamic SAROG).
# The paper's t is read as time in seconds (SI), so the obstacle moves at
# 0.001 m/s; see docs/interpretation.md and scenarios/extra/ for faster variants.
name: EN5
problem: Dynamic SAROG
description: "EN1 with the obstacle moving toward the robot: x = 5 - 0.001 t."
start: {x: 0.0, y: 5.0, theta: 0.0}
goal: {x: 10.0, y: 5.0}
obstacles:
  - {centre: [5, 5], radius: 0.5, velocity: [-0.001, 0]}
robot: diffbot
