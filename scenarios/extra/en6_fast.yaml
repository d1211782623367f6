# EN6 (Dynamic SSOD) with the paper's t read as the sample index at 100 Hz: 0.1 m/s.
name: EN6-fast
problem: Dynamic SSOD
description: "EN6 with the obstacles at 0.1 m/s instead of 0.001 m/s."
start: {x: 0.0, y: 5.0, theta: 0.0}
goal: {x: 10.0, y: 5.0}
obstacles:
  - {centre: [7, 6.5], radius: 0.5, velocity: [-0.1, 0]}
  - {centre: [7, 3.5], radius: 0.5, velocity: [-0.1, 0]}
robot: diffbot
