# EN5 (Dynamic SAROG) with the paper's t read as the sample index at 100 Hz: 0.1 m/s.
name: EN5-fast
problem: Dynamic SAROG
description: "EN5 with the obstacle at 0.1 m/s instead of 0.001 m/s."
start: {x: 0.0, y: 5.0, theta: 0.0}
goal: {x: 10.0, y: 5.0}
obstacles:
  - {centre: [5, 5], radius: 0.5, velocity: [-0.1, 0]}
robot: diffbot
