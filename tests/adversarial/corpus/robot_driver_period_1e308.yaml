# A driver loop period of 1e308 s
name: adv
start: {x: 0.0, y: 5.0, theta: 0.0}
goal: {x: 10.0, y: 5.0}
robot: {driver_period: 1.0e308}
