# ROBOTIS TurtleBot3 Burger, from its maker's published specifications. Every value
# names its source.
#
# [TB3]  ROBOTIS e-Manual, TurtleBot3, "Specifications", hardware table
#        (emanual.robotis.com/docs/en/platform/turtlebot3/specifications/): max
#        translational velocity 0.22 m/s, max rotational velocity 2.84 rad/s, size
#        138 x 178 x 192 mm (L x W x H), weight (+ SBC + battery + sensors) 1 kg.
# [SDF]  ROBOTIS-GIT/turtlebot3_simulations, turtlebot3_gazebo/models/turtlebot3_burger/
#        model.sdf: wheels at y = +-0.08 m, wheel radius 0.033 m, width 0.018 m, wheel
#        mass 0.0285 kg, base mass 0.826 kg, caster sphere behind the axle, base
#        collision box 0.140 x 0.140 m centred 0.032 m behind the axle.
# [XL430] ROBOTIS e-Manual, DYNAMIXEL XL430-W250 (the Burger's wheel servo, e-Manual
#        TurtleBot3 appendix "DYNAMIXEL"): gear ratio 258.5:1 (257.4:1 is the
#        2XL430-W250's), stall torque 1.4 N*m at 11.1 V, no-load speed 57 rev/min at
#        11.1 V (the Burger's 3-cell LiPo).
# [URDF] ROBOTIS-GIT/turtlebot3 (Apache-2.0), turtlebot3_description/urdf/
#        turtlebot3_burger.urdf.xacro: the laser's scan joint at xyz -0.032 0 0.172 from
#        base_link, base_link 0.010 m above base_footprint.
# [DERIV] Derived here where the maker publishes nothing; the derivation is on the line.
# [IAPF] Project choice where the maker publishes nothing.
name: turtlebot3_burger
wheel_radius: 0.033             # m        [SDF]
wheel_width: 0.018              # m        [SDF]
track: 0.160                    # m        [SDF] wheel separation 2 * 0.08
track_multiplier: 1.0           # 1        [IAPF] two wheels on one axle and a ball caster: nothing scrubs, the wheels turn the base as the unicycle model says
footprint_radius: 0.125         # m        [SDF] bounds the base box: its far corners are sqrt(0.102^2 + 0.070^2) = 0.124 m from the axle centre
body_height: 0.15               # m        [TB3] 192 mm overall, less wheels and lidar
body_mass: 0.843                # kg       [TB3] 1 kg total less two 0.0285 kg wheels and the model's two 0.05 kg casters (iapf.world.body.CASTER_MASS)
wheel_mass: 0.0285              # kg       [SDF]
caster_radius: 0.005            # m        [SDF] caster collision sphere
wheel_rolling_friction: 0.0003  # m        [IAPF] ~1 % of the wheel radius
caster_rolling_friction: 0.0005 # m        [IAPF] ~10 % of the caster radius
stall_torque: 1.4               # N*m      [XL430] at 11.1 V
no_load_speed: 5.97             # rad/s    [XL430] 57 rev/min at 11.1 V
gear_ratio: 258.5               # 1        [XL430]
rotor_inertia: 1.15e-7          # kg*m^2   [DERIV] not published: a solid rotor 10 mm across and 15 mm long at 7800 kg/m^3, m r^2 / 2; reflected 258.5^2 x = 7.7e-3 kg*m^2 at the wheel, 14 x the wheel's share of the robot
torque_time_constant: 0.002     # s        [IAPF] electrical L/R of a small cored motor (not published)
driver_kp: 0.74                 # N*m*s/rad [IAPF] the bandwidth 0.05 gave on the light wheel load (5.6e-4 kg*m^2), kept on the wheel with its reflected rotor (8.3e-3 kg*m^2)
driver_ki: 7.4                  # N*m/rad  [IAPF] integral corner at 10 rad/s
driver_period: 0.001           # s        [IAPF] 1 kHz speed loop (the XL430 firmware rate is not published)
max_wheel_speed: 5.4            # rad/s    [IAPF] 90 % of no-load: the servo cannot reach 0.22 m/s / 0.033 m = 6.7 rad/s at 11.1 V
v_max: 0.22                     # m/s      [TB3]
omega_max: 2.84                 # rad/s    [TB3]
a_max: 1.0                      # m/s^2    [IAPF] inside traction and motor limits
alpha_max: 4.0                  # rad/s^2  [IAPF]
drive: differential             # 1        [IAPF] two driven wheels and casters
wheelbase: 0.0                  # m        [IAPF] one axle
footprint_length: 0.0           # m        [IAPF] none: the footprint is the circle
footprint_width: 0.0            # m        [IAPF] none: the footprint is the circle
ground_clearance: 0.03          # m        [IAPF] chassis bottom above the ground, as before the field existed
# The LDS laser: ROBOTIS-GIT/turtlebot3, turtlebot3_description/urdf/turtlebot3_burger.urdf
# (Apache-2.0): scan_joint at xyz -0.032 0 0.172 from base_link, base_joint 0.010 above
# base_footprint (the ground); the wheel axle lies on base_link's x = 0.
lidar_x: -0.032                 # m        [URDF]
lidar_y: 0.0                    # m        [URDF]
lidar_z: 0.182                  # m        [URDF] 0.010 + 0.172
