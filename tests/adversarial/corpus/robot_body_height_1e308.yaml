# A chassis 1e308 m tall (PyBullet failed building it)
name: adv
start: {x: 0.0, y: 5.0, theta: 0.0}
goal: {x: 10.0, y: 5.0}
robot: {body_height: 1.0e308}
