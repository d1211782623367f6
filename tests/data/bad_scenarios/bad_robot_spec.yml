# An invalid robot spec, named by robot_spec_invalid.yaml (.yml: not itself a scenario).
name: bad_robot
track: -0.3
