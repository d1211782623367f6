# The one source of the default differential-drive robot's numbers. Read by
# iapf.world.robot.RobotSpec; the URDF (diffbot.urdf), the MJCF, the command limiter,
# the wheel-speed mapper, the motor model and the kinematic collision radius all come
# from these numbers. Every value names its source.
#
# [P37D] Pololu, "37D Metal Gearmotors", datasheet Rev 1.2: performance summary, 12 V,
#        30:1 gear ratio (items 4742/4752): no load 330 RPM, stall extrapolation
#        140 kg*mm (= 1.37 N*m), stall current 5.5 A.
# [DERIV] Derived here where the maker publishes nothing; the derivation is on the line.
# [IAPF] Project choice for this package's scenes (a generic 0.4 m research base),
#        unchanged from the first design.
name: diffbot
wheel_radius: 0.05              # m        [IAPF]
wheel_width: 0.03               # m        [IAPF]
track: 0.30                     # m        [IAPF] distance between the wheel contact points
track_multiplier: 1.0           # 1        [IAPF] two wheels on one axle and casters: nothing scrubs, the wheels turn the base as the unicycle model says
footprint_radius: 0.20          # m        [IAPF] radius of the circle bounding the robot seen from above
body_height: 0.08               # m        [IAPF]
body_mass: 4.0                  # kg       [IAPF] chassis, battery and payload
wheel_mass: 0.3                 # kg       [P37D] gearmotor ~0.2 kg (datasheet dimensions page) + wheel
caster_radius: 0.025            # m        [IAPF]
wheel_rolling_friction: 0.0005  # m        [IAPF] rubber tyre on hard floor, lever arm ~1 % of r
caster_rolling_friction: 0.001  # m        [IAPF] ball caster, lever arm ~4 % of its radius
stall_torque: 1.37              # N*m      [P37D] 140 kg*mm stall extrapolation at 12 V
no_load_speed: 34.6             # rad/s    [P37D] 330 RPM at 12 V
gear_ratio: 30.0                # 1        [P37D] 30:1 version
rotor_inertia: 3.7e-6           # kg*m^2   [DERIV] not on the datasheet: a solid rotor 20 mm across and 30 mm long at 7800 kg/m^3 (steel and copper), m r^2 / 2; reflected 30^2 x = 3.3e-3 kg*m^2 at the wheel
torque_time_constant: 0.002     # s        [IAPF] electrical L/R of a small brushed motor (not on the datasheet)
driver_kp: 0.31                 # N*m*s/rad [IAPF] ~32 rad/s speed-loop bandwidth on the loaded wheel (half the robot's mass at r, the wheel and the reflected rotor: 9.6e-3 kg*m^2), as 0.2 gave before the rotor was counted
driver_ki: 3.1                  # N*m/rad  [IAPF] integral corner at 10 rad/s
driver_period: 0.001           # s        [IAPF] 1 kHz speed loop, as hobby motor drivers run it
max_wheel_speed: 20.0           # rad/s    [IAPF] 58 % of no-load speed, leaving the driver torque headroom
v_max: 1.0                      # m/s      [IAPF] = max_wheel_speed * wheel_radius
omega_max: 4.0                  # rad/s    [IAPF] below 2 * v_max / track = 6.7 rad/s
a_max: 1.0                      # m/s^2    [IAPF] well inside traction (mu g) and motor (2 tau_stall / (r m) = 12 m/s^2)
alpha_max: 4.0                  # rad/s^2  [IAPF] the same wheel acceleration as a_max at track / 2
drive: differential             # 1        [IAPF] two driven wheels and casters
wheelbase: 0.0                  # m        [IAPF] one axle
footprint_length: 0.0           # m        [IAPF] none: the footprint is the circle
footprint_width: 0.0            # m        [IAPF] none: the footprint is the circle
ground_clearance: 0.03          # m        [IAPF] chassis bottom above the ground, as before the field existed
lidar_x: 0.0                    # m        [IAPF] laser over the axle midpoint
lidar_y: 0.0                    # m        [IAPF]
lidar_z: 0.15                   # m        [IAPF] above the 0.11 m chassis top, below the 0.5 m obstacles
