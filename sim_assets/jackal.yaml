# Clearpath Robotics Jackal, a four-wheel skid-steer field base, from its maker's
# published figures and its ROS description and control packages. Every value names
# its source; where the maker publishes nothing the value is derived and says so.
#
# [JDS]  Clearpath Robotics, "Jackal Unmanned Ground Vehicle" datasheet (Sept 2020):
#        external dimensions 508 x 430 x 250 mm (L x W x H), weight 17 kg, maximum
#        speed 2.0 m/s, drive power 500 W, ground clearance 65 mm.
# [JDESC] github.com/jackal/jackal, jackal_description/urdf/jackal.urdf.xacro (BSD):
#        wheelbase 0.262 m, track 0.37559 m, wheel radius 0.098 m, width 0.040 m,
#        wheel mass 0.477 kg, chassis mass 16.523 kg, chassis collision box
#        0.420 x 0.310 x 0.184 m, wheel axles 0.0345 m above the chassis bottom
#        (so the chassis bottom is 0.098 - 0.0345 = 0.0635 m above the ground), tyre
#        mu 0.5; "Jackal has only two motors, one per side".
# [JCTL] github.com/jackal/jackal, jackal_control/config/control.yaml (BSD): wheels
#        driven as pairs (left: front_left, rear_left; right: front_right,
#        rear_right), max linear velocity 2.0 m/s, max angular velocity 4.0 rad/s,
#        max linear acceleration 20.0 m/s^2, max angular acceleration 25.0 rad/s^2,
#        wheel_separation_multiplier 1.5 (the skid base's effective track).
# [DERIV] Derived here from the figures above where nothing is published (the motor
#        maker, gear ratio and torque-speed line of Jackal's drive are not published
#        by Clearpath): the derivation is on the line.
# [IAPF] Project choice, as for the package's other robots.
name: jackal
wheel_radius: 0.098             # m        [JDESC]
wheel_width: 0.040              # m        [JDESC]
track: 0.37559                  # m        [JDESC] between the left and right wheel centres
footprint_radius: 0.3328        # m        [DERIV] half diagonal of the [JDS] 0.508 x 0.430 m plan, rounded up
body_height: 0.184              # m        [JDESC] chassis collision box height
body_mass: 16.523               # kg       [JDESC] chassis without wheels
wheel_mass: 0.477               # kg       [JDESC] each of the four wheels
caster_radius: 0.025            # m        [IAPF] unused: a skid-steer base has no caster
wheel_rolling_friction: 0.001   # m        [IAPF] ~1 % of the wheel radius, as for the other robots
caster_rolling_friction: 0.001  # m        [IAPF] unused: a skid-steer base has no caster
stall_torque: 39.0              # N*m      [DERIV] per side motor: 4 P / w0 with P = 250 W ([JDS] 500 W over two motors) as the peak output, rounded
no_load_speed: 25.5             # rad/s    [DERIV] 2.0 m/s ([JDS]) at 80 % of no-load speed: 2.0 / 0.098 / 0.8
gear_ratio: 16.0                # 1        [DERIV] not published: a 24 V brushed motor's ~4000 rev/min (419 rad/s) no-load over no_load_speed 25.5 rad/s, rounded
rotor_inertia: 1.2e-4           # kg*m^2   [DERIV] not published: a 250 W-class rotor, solid, 40 mm across and 60 mm long at 7800 kg/m^3, m r^2 / 2; reflected 16^2 x = 0.031 kg*m^2 at each side's drive
torque_time_constant: 0.002     # s        [IAPF] electrical L/R of a brushed motor (not published)
driver_kp: 2.7                  # N*m*s/rad [IAPF] the bandwidth 2.0 gave on a side's load (half the 18.4 kg base at r and two wheels: 0.093 kg*m^2), kept with the reflected rotor (0.124 kg*m^2)
driver_ki: 27.0                 # N*m/rad  [IAPF] integral corner at 10 rad/s, as for the other robots
driver_period: 0.001            # s        [IAPF] 1 kHz speed loop (the firmware rate is not published)
max_wheel_speed: 20.41          # rad/s    [DERIV] v_max / wheel_radius = 2.0 / 0.098
v_max: 2.0                      # m/s      [JCTL] also [JDS]
omega_max: 4.0                  # rad/s    [JCTL]
a_max: 2.0                      # m/s^2    [DERIV] [JCTL]'s 20 m/s^2 exceeds traction (mu g = 0.5 * 9.81 = 4.9 m/s^2, [JDESC] mu); kept well inside it, as skid turning takes grip too
alpha_max: 10.0                 # rad/s^2  [DERIV] the same wheel acceleration as a_max at track / 2 (2.0 / 0.188 = 10.6), below [JCTL]'s 25 rad/s^2
drive: skid                     # 1        [JCTL] four wheels driven as left and right pairs
wheelbase: 0.262                # m        [JDESC]
footprint_length: 0.508         # m        [JDS]
footprint_width: 0.430          # m        [JDS]
ground_clearance: 0.0635        # m        [JDESC] 0.098 - 0.0345 m; [JDS] gives 65 mm
track_multiplier: 1.5           # 1        [JCTL] wheel_separation_multiplier: the wheels are commanded as if 1.5 x track apart, as scrub slows the turn
# The laser as the BARN Challenge mounts it ([BARN] run.py: JACKAL_LASER_MODEL ust10,
# JACKAL_LASER_OFFSET "-0.065 0 0.01" from the front mount). [JDESC]: front_mount is
# mount_spacing 0.120 m ahead of mid_mount, which sits chassis_height 0.184 m above the
# chassis origin; [JUST] jackal_description/urdf/accessories/hokuyo_ust10.urdf.xacro puts
# the focal point 0.0474 m above the bracket. The chassis origin is 0.0635 m above the
# ground (ground_clearance above).
lidar_x: 0.055                  # m        [BARN][JDESC] 0.120 - 0.065
lidar_y: 0.0                    # m        [BARN]
lidar_z: 0.3049                 # m        [BARN][JDESC][JUST] 0.0635 + 0.184 + 0.01 + 0.0474
