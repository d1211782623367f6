# The one source of the differential-drive robot's dimensions.
# Read by iapf.robot.RobotSpec; the URDF (diffbot.urdf), the wheel-speed mapper and the
# kinematic model's collision radius all come from these numbers.
name: diffbot
wheel_radius: 0.05        # m
wheel_width: 0.03         # m
track: 0.30               # m, distance between the two wheel contact points
footprint_radius: 0.20    # m, radius of the circle that bounds the robot seen from above
body_height: 0.08         # m
body_mass: 4.0            # kg
wheel_mass: 0.3           # kg
caster_radius: 0.025      # m
max_wheel_speed: 20.0     # rad/s
wheel_motor_force: 20.0   # N*m, maximum torque of each wheel's velocity motor
