"""The robot and a scenario's world as MJCF, rendered from the same spec (pure strings).

The robot is the URDF's (:mod:`iapf.physics.urdf`): the same chassis cylinder,
casters, masses, inertias and centre of mass, from the same
:class:`~iapf.world.robot.RobotSpec`, and wheels that collide as spheres of the
wheel radius with the ground only, as in the URDF (why:
:data:`iapf.physics.urdf.WHEEL_COLLISION`). The chassis body's frame is the axle
midpoint, so the free joint's position is the robot's reference point.

Friction: MuJoCo takes the larger of two geoms' coefficients (and contact
dimensions) where Bullet multiplies them. The ground is given zero friction and
``condim="1"``, and each robot geom the product ``own × ground_friction``, so a
contact's coefficient equals Bullet's. Casters with zero friction use ``condim="1"``
(frictionless normal contact); wheels, and casters with friction, use ``condim="3"``
(sliding friction only): the spec's rolling resistance is applied by the plant, the
same way in both engines (:mod:`iapf.drive.rolling`).

Contact filtering (``contype``/``conaffinity``): the robot touches the ground and the
obstacles; obstacles never touch the ground (a moving one is placed by the plant).
Moving obstacles are bodies on two slide joints whose position and velocity the
plant sets every physics step, so a contact sees their real velocity.
"""

from __future__ import annotations

import math

from iapf.world.body import (
    CASTER_MASS,
    COM_BEHIND_AXLE,
    FRONT_CASTER_GAP,
    body_centre_height,
    caster_offset,
    chassis_inertia,
)
from iapf.world.robot import RobotSpec
from iapf.world.scenario import Scenario

#: Mass of a moving obstacle [kg]: only its placement matters, it is never pushed.
MOVING_OBSTACLE_MASS = 1000.0
#: Contact stiffness of the wheels and casters: a 4 ms time constant (MuJoCo's default
#: is 20 ms) keeps them from sinking millimetres into the ground and tilting the robot.
_STIFF = 'solref="0.004 1"'
#: contype/conaffinity bits: ground 1, obstacles 2, robot both.
_GROUND, _OBSTACLE, _ROBOT = 1, 2, 3


def _f(value: float) -> str:
    text = f"{value:.9g}"
    return "0" if text == "-0" else text


def _v(*values: float) -> str:
    return " ".join(_f(v) for v in values)


def _friction(slide: float) -> str:
    return f'friction="{_v(slide, 0.0, 0.0)}"'


def robot_body(spec: RobotSpec, scenario: Scenario) -> str:
    """The robot's ``<body>`` at the scenario's start pose (MJCF text)."""
    if spec.drive == "skid":
        return _skid_body(spec, scenario)
    phys, start = scenario.physics, scenario.start
    r = spec.wheel_radius
    rb, hb, mb = spec.footprint_radius, spec.body_height, spec.body_mass
    zb = body_centre_height(spec)
    side = mb * (3 * rb**2 + hb**2) / 12
    ground = phys.ground_friction
    wheel_mu = phys.wheel_friction * ground
    caster_mu = phys.caster_friction * ground
    rc = spec.caster_radius
    caster_i = 0.4 * CASTER_MASS * rc**2
    contact = f'contype="{_ROBOT}" conaffinity="{_ROBOT}"'
    quat = _v(math.cos(0.5 * start.theta), 0.0, 0.0, math.sin(0.5 * start.theta))
    lines = [
        f'    <body name="robot" pos="{_v(start.x, start.y, r)}" quat="{quat}">',
        '      <freejoint name="robot_free"/>',
        f'      <inertial pos="{_v(-COM_BEHIND_AXLE, 0.0, zb)}" mass="{_f(mb)}"'
        f' diaginertia="{_v(side, side, mb * rb**2 / 2)}"/>',
        f'      <geom name="chassis" type="cylinder" size="{_v(rb, hb / 2)}"'
        f' pos="{_v(0.0, 0.0, zb)}" {contact} friction="0.5 0 0" mass="0"/>',
    ]
    x, y, z = caster_offset(spec)
    for name, sign, lift in (("rear", 1.0, 0.0), ("front", -1.0, FRONT_CASTER_GAP)):
        if caster_mu > 0.0:
            dims = f'condim="3" {_friction(caster_mu)}'
        else:
            dims = 'condim="1" friction="0 0 0"'
        lines += [
            f'      <body name="{name}_caster" pos="{_v(sign * x, y, z + lift)}">',
            f'        <inertial pos="0 0 0" mass="{_f(CASTER_MASS)}"'
            f' diaginertia="{_v(caster_i, caster_i, caster_i)}"/>',
            f'        <geom name="{name}_caster" type="sphere" size="{_f(rc)}" {contact} {dims}'
            f' {_STIFF} mass="0"/>',
            "      </body>",
        ]
    lines += _wheels(spec, wheel_mu)
    lines.append("    </body>")
    return "\n".join(lines)


def _wheels(spec: RobotSpec, wheel_mu: float) -> list[str]:
    """The driven wheels' bodies, at :attr:`RobotSpec.wheel_offsets` (MJCF lines).

    Each motor's rotor inertia reflected through its gearbox is the joint's
    ``armature`` (one motor per side: a skid base's rear wheels are geared to it).
    """
    r, w, m = spec.wheel_radius, spec.wheel_width, spec.wheel_mass
    wheel_side = m * (3 * r**2 + w**2) / 12
    touch = f'contype="{_GROUND}" conaffinity="{_GROUND}"'
    lines = []
    for name, x, y in spec.wheel_offsets:
        lines += [
            f'      <body name="{name}_wheel" pos="{_v(x, y, 0.0)}">',
            f'        <joint name="{name}_wheel_joint" type="hinge" axis="0 1 0"'
            f' armature="{_f(0.0 if name.startswith("rear") else spec.reflected_inertia)}"/>',
            f'        <inertial pos="0 0 0" mass="{_f(m)}"'
            f' diaginertia="{_v(wheel_side, m * r**2 / 2, wheel_side)}"/>',
            # A sphere touching the ground only, as in the URDF.
            f'        <geom name="{name}_wheel" type="sphere" size="{_f(r)}"'
            f' {touch} condim="3" {_STIFF} {_friction(wheel_mu)} mass="0"/>',
            "      </body>",
        ]
    return lines


def _skid_body(spec: RobotSpec, scenario: Scenario) -> str:
    """A four-wheel skid-steer base, as :func:`iapf.physics.urdf.render_urdf` builds it:
    the box chassis (centre of mass at its centre) and four wheel cylinders."""
    phys, start = scenario.physics, scenario.start
    hb, mb = spec.body_height, spec.body_mass
    zb = body_centre_height(spec)
    box = spec.footprint
    if box.is_box:
        chassis = f'type="box" size="{_v(box.half_length, box.half_width, hb / 2)}"'
    else:
        chassis = f'type="cylinder" size="{_v(spec.footprint_radius, hb / 2)}"'
    wheel_mu = phys.wheel_friction * phys.ground_friction
    contact = f'contype="{_ROBOT}" conaffinity="{_ROBOT}"'
    quat = _v(math.cos(0.5 * start.theta), 0.0, 0.0, math.sin(0.5 * start.theta))
    lines = [
        f'    <body name="robot" pos="{_v(start.x, start.y, spec.wheel_radius)}" quat="{quat}">',
        '      <freejoint name="robot_free"/>',
        f'      <inertial pos="{_v(0.0, 0.0, zb)}" mass="{_f(mb)}"'
        f' diaginertia="{_v(*chassis_inertia(spec))}"/>',
        f'      <geom name="chassis" {chassis} pos="{_v(0.0, 0.0, zb)}" {contact}'
        ' friction="0.5 0 0" mass="0"/>',
        *_wheels(spec, wheel_mu),
        "    </body>",
    ]
    return "\n".join(lines)


def _gears(spec: RobotSpec) -> list[str]:
    """A skid drive's rear wheels turn with the wheel ahead (one motor per side)."""
    if spec.drive != "skid":
        return []
    return [
        "  <equality>",
        *(
            f'    <joint joint1="rear_{side}_wheel_joint" joint2="{side}_wheel_joint"'
            ' polycoef="0 1 0 0 0"/>'
            for side in ("left", "right")
        ),
        "  </equality>",
    ]


def _obstacles(scenario: Scenario) -> list[str]:
    half = 0.5 * scenario.physics.obstacle_height
    contact = f'contype="{_OBSTACLE}" conaffinity="{_OBSTACLE}"'
    lines = []
    for k, obs in enumerate(scenario.obstacles):
        x, y = obs.centre
        geom = (
            f'<geom name="obstacle{k}" type="cylinder" size="{_v(obs.radius, half)}"'
            f' {contact} friction="0.5 0 0"'
        )
        if not obs.moving:
            lines.append(f'    {geom} pos="{_v(x, y, half)}"/>')
            continue
        lines += [
            f'    <body name="obstacle{k}" pos="{_v(x, y, half)}">',
            f'      <joint name="obstacle{k}_x" type="slide" axis="1 0 0"/>',
            f'      <joint name="obstacle{k}_y" type="slide" axis="0 1 0"/>',
            f'      {geom} mass="{_f(MOVING_OBSTACLE_MASS)}"/>',
            "    </body>",
        ]
    return lines


def render_mjcf(scenario: Scenario) -> str:
    """The MJCF of ``scenario``'s world: ground, obstacles, the robot and its two motors.

    Deterministic: the same scenario gives the same bytes. The motors are plain torque
    actuators (gear 1, unlimited): the motor model bounds the torque.
    """
    spec, phys = scenario.robot, scenario.physics
    parts = [
        f'<mujoco model="{spec.name}">',
        f'  <option timestep="{_f(phys.physics_dt)}" gravity="{_v(0.0, 0.0, -phys.gravity)}"'
        ' integrator="implicitfast"/>',
        "  <worldbody>",
        f'    <geom name="ground" type="plane" size="0 0 1" contype="{_GROUND}"'
        f' conaffinity="{_GROUND}" condim="1" friction="0 0 0"/>',
        *_obstacles(scenario),
        robot_body(spec, scenario),
        "  </worldbody>",
        *_gears(spec),
        "  <actuator>",
        '    <motor name="left_motor" joint="left_wheel_joint" gear="1"/>',
        '    <motor name="right_motor" joint="right_wheel_joint" gear="1"/>',
        "  </actuator>",
        "</mujoco>",
        "",
    ]
    return "\n".join(parts)
