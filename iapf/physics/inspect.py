"""Measure a robot URDF in PyBullet, to check it against the spec it was rendered from."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import pybullet as p

from iapf.physics.frames import tilt_of


@dataclass(frozen=True, slots=True)
class MeasuredRobot:
    """Dimensions of a robot as PyBullet sees it after it settles on flat ground.

    Attributes
    ----------
    wheel_radius, wheel_width
        From the wheels' tyres, their visual cylinders [m] (mean of the two wheels;
        they collide as spheres of the same radius with the ground only, see
        :data:`iapf.physics.urdf.WHEEL_COLLISION`).
    track
        Distance between the two wheel centres [m].
    footprint_radius
        Largest horizontal distance from the axle midpoint to any point of any
        link's bounding box, seen from above [m].
    axle_height
        Height of the wheel centres above the ground once settled [m].
    tilt
        Tilt from upright once settled [rad].
    joints
        Joint name to PyBullet joint type (0 revolute, 4 fixed).
    """

    wheel_radius: float
    wheel_width: float
    track: float
    footprint_radius: float
    axle_height: float
    tilt: float
    joints: dict[str, int]


def _footprint(
    client: int, robot: int, links: list[int], centre: tuple[float, float], tyres: float
) -> float:
    """Radius of the robot seen from above, around ``centre`` [m].

    The chassis counts with its collision cylinder's radius (its axis-aligned box
    would overstate it by the corners), or a box chassis with its half diagonal; every
    other link with the farthest corner of its box, so a caster sticking out past the
    chassis would show; the wheels (which touch the ground only) count with ``tyres``,
    their tyres' reach.
    """
    chassis = p.getCollisionShapeData(robot, -1, physicsClientId=client)[0]
    if chassis[2] == p.GEOM_BOX:  # box dimensions are the full (length, width, height)
        reach = 0.5 * math.hypot(float(chassis[3][0]), float(chassis[3][1]))
    else:
        reach = float(chassis[3][1])  # cylinder dimensions are (length, radius, 0)
    reach = max(reach, tyres)
    for link in links:
        lo, hi = p.getAABB(robot, link, physicsClientId=client)
        for x in (lo[0], hi[0]):
            for y in (lo[1], hi[1]):
                reach = max(reach, math.hypot(x - centre[0], y - centre[1]))
    return reach


def measure_robot(
    urdf: Path | str, settle_steps: int = 500, physics_dt: float = 0.001
) -> MeasuredRobot:
    """Load ``urdf`` at the origin on a plane in a private DIRECT client and measure it.

    Parameters
    ----------
    urdf
        The robot description.
    settle_steps
        Physics steps under gravity before measuring heights and tilt.
    physics_dt
        Physics step [s].
    """
    client = int(p.connect(p.DIRECT))
    try:
        p.setGravity(0.0, 0.0, -9.81, physicsClientId=client)
        p.setPhysicsEngineParameter(fixedTimeStep=physics_dt, physicsClientId=client)
        plane = p.createCollisionShape(p.GEOM_PLANE, physicsClientId=client)
        p.createMultiBody(0.0, plane, physicsClientId=client)
        flags = p.URDF_USE_INERTIA_FROM_FILE | p.URDF_USE_IMPLICIT_CYLINDER  # as the plant loads it
        robot = p.loadURDF(
            str(urdf), basePosition=(0.0, 0.0, 0.2), flags=flags, physicsClientId=client
        )
        count = p.getNumJoints(robot, physicsClientId=client)
        joints = {
            p.getJointInfo(robot, j, physicsClientId=client)[1].decode(): j for j in range(count)
        }
        kinds = {
            name: int(p.getJointInfo(robot, j, physicsClientId=client)[2])
            for name, j in joints.items()
        }
        # Stand it on its wheels (no drop, no bounce), then let it settle. The reset
        # places the centre of mass, which sits com_z above the axle.
        wheel = p.getCollisionShapeData(robot, joints["left_wheel_joint"], physicsClientId=client)
        com_z = p.getDynamicsInfo(robot, -1, physicsClientId=client)[3][2]
        height = float(wheel[0][3][1]) + float(com_z)
        p.resetBasePositionAndOrientation(
            robot, (0.0, 0.0, height), (0.0, 0.0, 0.0, 1.0), physicsClientId=client
        )
        for _ in range(settle_steps):
            p.stepSimulation(physicsClientId=client)
        wheels = [joints["left_wheel_joint"], joints["right_wheel_joint"]]
        looks = {int(v[1]): v for v in p.getVisualShapeData(robot, physicsClientId=client)}
        # Cylinder dimensions are reported as (length, radius, 0).
        radius = sum(float(looks[w][3][1]) for w in wheels) / 2
        width = sum(float(looks[w][3][0]) for w in wheels) / 2
        centres = [p.getLinkState(robot, w, physicsClientId=client)[4] for w in wheels]
        track = math.dist(centres[0], centres[1])
        # The base frame's origin: the mean of every wheel centre (one axle or two).
        hub_joints = [j for name, j in joints.items() if name.endswith("wheel_joint")]
        hubs = [p.getLinkState(robot, j, physicsClientId=client)[4] for j in hub_joints]
        mid = (sum(c[0] for c in hubs) / len(hubs), sum(c[1] for c in hubs) / len(hubs))
        # Each tyre's outer corner seen from above (the robot stands level, facing x).
        tyres = max(
            math.hypot(abs(c[0] - mid[0]) + radius, abs(c[1] - mid[1]) + 0.5 * width) for c in hubs
        )
        others = [k for k in range(count) if k not in hub_joints]
        _, q = p.getBasePositionAndOrientation(robot, physicsClientId=client)
        return MeasuredRobot(
            wheel_radius=radius,
            wheel_width=width,
            track=track,
            footprint_radius=_footprint(client, robot, others, mid, tyres),
            axle_height=0.5 * (centres[0][2] + centres[1][2]),
            tilt=tilt_of(q),
            joints=kinds,
        )
    finally:
        p.disconnect(physicsClientId=client)
