"""Building the PyBullet world of a scenario: ground, cylinder obstacles, the robot.

Every call passes ``physicsClientId`` so several clients could coexist; the package
itself keeps one client per plant. Friction is set per link from
:class:`iapf.world.settings.PhysicsParams`; Bullet multiplies the two bodies' coefficients
at a contact, so a wheel on the ground grips with ``wheel_friction *
ground_friction`` (1.0 by default) and the casters with ``caster_friction *
ground_friction`` (0 by default: ideal ball casters). The chassis and the obstacles
keep PyBullet's default lateral friction (0.5); they only meet in a collision, which
ends the run. Bullet's own rolling and spinning friction are off on every robot link:
the spec's rolling resistance is applied by the plant, the same way in both engines
(:mod:`iapf.drive.rolling`).

The wheel joints' default velocity motors are switched off (zero force): the wheels
are driven by torque alone, from the motor model (:mod:`iapf.drive.motor`). Moving
obstacles are kinematic bodies (mass 0, their velocity set): Bullet carries them
along, nothing pushes them, and a contact with one sees the relative velocity it
would really have.

Cylinders (chassis, wheels, obstacles) are Bullet's implicit cylinders, not the
convex meshes PyBullet makes of URDF cylinders by default: polygonal wheels roll
bumpily, and exact shapes make :func:`closest_clearance` agree with circle geometry.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import pybullet as p

from iapf.world.motion import ObstacleMotion
from iapf.world.scenario import Obstacle, Scenario

#: Quaternion (x, y, z, w) of no rotation.
IDENTITY = (0.0, 0.0, 0.0, 1.0)
#: Largest force [N] the gear between a skid drive's front and rear wheel may carry:
#: far above any traction force, so the coupling never gives.
GEAR_FORCE = 1.0e4
#: Above this many obstacles one query for all the robot's contacts is cheaper than a
#: distance test per obstacle (:class:`iapf.physics.readback.Readback`); and above this
#: many static obstacles they are built as a few static bodies of up to
#: :data:`CYLINDERS_PER_BODY` cylinders each, neighbours together (Bullet updates every
#: body's bounds each step: 209 separate static cylinders make a step of the robot
#: about 4x as costly as none). Up to it each obstacle stays a body of its own, as the
#: paper's scenes have always been simulated.
SCAN_UP_TO = 16
#: Most cylinders PyBullet puts in one compound collision shape.
CYLINDERS_PER_BODY = 16
#: Collision filter bits: the ground's group, and the wheels' group; a wheel's mask is
#: the ground alone (its collision sphere reaches past the tyre's sides; see
#: :data:`iapf.physics.urdf.WHEEL_COLLISION`).
GROUND_GROUP, WHEEL_GROUP = 4, 8
#: The group of the robot's other links (chassis, casters: PyBullet's default group of a
#: moving link, ``btBroadphaseProxy::DefaultFilter``, which is also a ray's; they keep
#: it unset, as setting a link's filter re-inserts its broadphase proxy, which reorders
#: Bullet's pairs and so the round-off of every run), and the static fields' group. A
#: static field's mask is :data:`ROBOT_GROUP` alone: only the chassis and the casters
#: can meet it. Without it every cylinder standing on the ground is a pair of the
#: broadphase that the narrowphase tests each step (Bullet skips two static bodies only
#: by their default masks, which the ground's and the static fields' are not): with
#: BARN's 300 cylinders that was three quarters of a physics step's cost
#: (docs/physics.md, "In clutter"). A scene's obstacles of their own (up to
#: :data:`SCAN_UP_TO`, and every moving one) keep PyBullet's default group and mask, as
#: they always had: their pairs with the ground cost nothing that shows, and a pair of
#: two immovable bodies moves neither, so the paper's scenes run as they always ran (to
#: the last digit). Under the "both ways" rule a wheel, whose mask is the ground alone,
#: meets none of them either way.
ROBOT_GROUP, OBSTACLE_GROUP = 1, 16
#: PyBullet's ``collisionFilterMode`` 0 (``B3_FILTER_GROUPAMASKB_AND_GROUPBMASKA``): two
#: bodies collide only when each one's group is in the other's mask, the rule PyBullet's
#: quickstart guide states for ``setCollisionFilterGroupMask``. PyBullet's default is
#: mode 1, "either way" (bullet3 issue 4148, measured with this package's PyBullet):
#: under it a wheel whose mask is the ground alone still meets every obstacle, whose
#: own mask takes every group. The Jackal's wheel spheres reach 0.07 m past the sides
#: of its box footprint: in BARN they touched cylinders the box cleared by 0.04-0.07 m
#: and ended runs as collisions that no real tyre makes (docs/barn.md, "Bullet's collisions").
COLLISION_FILTER_AND = 0
#: Obstacle colour in the GUI (RGBA).
_OBSTACLE_RGBA = (0.8, 0.3, 0.2, 1.0)


@dataclass(frozen=True, slots=True)
class World:
    """Body and joint ids of one built world, cached so the loop never looks them up.

    Attributes
    ----------
    client
        PyBullet physics client id.
    robot, ground
        Body ids.
    obstacles
        Body id of each scenario obstacle, in scenario order (static obstacles beyond
        :data:`SCAN_UP_TO` share one body).
    moving
        ``(body id, obstacle index)`` of each moving obstacle (kinematic, velocity set),
        placed where :attr:`motion` has it.
    motion
        The obstacles' motion model (:mod:`iapf.world.motion`).
    wheels
        Joint indices of the left and right wheel.
    body_link
        Link index of the chassis (``-1``, the base).
    com_offset
        Chassis centre of mass in the base link frame [m]; PyBullet reports the base
        pose at the centre of mass, the robot's reference point is the axle midpoint.
    half_height
        Obstacle cylinders' half height [m] (their centre's z).
    rear_caster
        Link index of the rear caster (``None`` on a base without casters).
    """

    client: int
    robot: int
    ground: int
    obstacles: tuple[int, ...]
    moving: tuple[tuple[int, int], ...]
    motion: ObstacleMotion
    wheels: tuple[int, int]
    body_link: int
    com_offset: tuple[float, float, float]
    half_height: float
    rear_caster: int | None = None


def configure(client: int, scenario: Scenario, physics_dt: float, per_call: int = 1) -> None:
    """Reset the client and set gravity, the time step and determinism.

    Each ``stepSimulation`` call advances ``per_call`` physics steps of ``physics_dt``
    [s] (Bullet's ``numSubSteps``); the joint torques set before the call act on all
    of them, as a motor driver holds its output between ticks.
    """
    p.resetSimulation(physicsClientId=client)
    p.setGravity(0.0, 0.0, -scenario.physics.gravity, physicsClientId=client)
    # numSubSteps=0 when per_call is 1: one stepSimulation is exactly one physics_dt.
    # Deterministic overlapping pairs make the broadphase order, hence the trajectory,
    # repeatable. The collision filter's rule is set to "both ways" (see
    # :data:`COLLISION_FILTER_AND`): PyBullet's default is the other.
    p.setPhysicsEngineParameter(
        fixedTimeStep=physics_dt * per_call,
        numSubSteps=per_call if per_call > 1 else 0,
        deterministicOverlappingPairs=1,
        collisionFilterMode=COLLISION_FILTER_AND,
        physicsClientId=client,
    )


def build_world(client: int, scenario: Scenario, urdf: Path, *, visual: bool = False) -> World:
    """Create ground, obstacles and robot in an already configured client.

    Parameters
    ----------
    client
        PyBullet client id (see :func:`configure`).
    scenario
        Start pose, obstacles, friction and obstacle height.
    urdf
        The robot's URDF, rendered from ``scenario.robot``.
    visual
        Also create visual shapes for obstacles (for the GUI; DIRECT needs none).
    """
    phys = scenario.physics
    plane = p.createCollisionShape(p.GEOM_PLANE, physicsClientId=client)
    ground = p.createMultiBody(0.0, plane, physicsClientId=client)
    p.changeDynamics(ground, -1, lateralFriction=phys.ground_friction, physicsClientId=client)
    p.setCollisionFilterGroupMask(ground, -1, GROUND_GROUP, -1, physicsClientId=client)
    half = 0.5 * phys.obstacle_height
    still = [k for k, o in enumerate(scenario.obstacles) if not o.moving]
    body_of: dict[int, int] = {}
    if len(still) > SCAN_UP_TO:
        for group in _neighbours(scenario.obstacles, still):
            field = _static_field(
                client,
                [scenario.obstacles[k] for k in group],
                phys.obstacle_height,
                visual=visual,
            )
            body_of.update(dict.fromkeys(group, field))
    ids = tuple(
        body_of[k] if k in body_of else _obstacle(client, o, phys.obstacle_height, visual=visual)
        for k, o in enumerate(scenario.obstacles)
    )
    motion = scenario.motion
    moving = tuple((body, k) for k, body in enumerate(ids) if motion.moving[k])
    robot, wheels, caster = _robot(client, scenario, urdf)
    com = p.getDynamicsInfo(robot, -1, physicsClientId=client)[3]
    return World(
        client=client,
        robot=robot,
        ground=ground,
        obstacles=ids,
        moving=moving,
        motion=motion,
        wheels=wheels,
        body_link=-1,
        com_offset=(float(com[0]), float(com[1]), float(com[2])),
        half_height=half,
        rear_caster=caster,
    )


def _neighbours(obstacles: tuple[Obstacle, ...], indices: list[int]) -> list[list[int]]:
    """``indices`` split into groups of at most :data:`CYLINDERS_PER_BODY` neighbours:
    halved at the median along the wider side of their bounding box, recursively."""
    if len(indices) <= CYLINDERS_PER_BODY:
        return [indices]
    xs = [obstacles[k].centre[0] for k in indices]
    ys = [obstacles[k].centre[1] for k in indices]
    axis = 0 if max(xs) - min(xs) >= max(ys) - min(ys) else 1
    ordered = sorted(indices, key=lambda k: (obstacles[k].centre[axis], k))
    half = len(ordered) // 2
    return _neighbours(obstacles, ordered[:half]) + _neighbours(obstacles, ordered[half:])


def _static_field(client: int, obstacles: list[Obstacle], height: float, *, visual: bool) -> int:
    """One static body (mass 0) of up to :data:`CYLINDERS_PER_BODY` vertical cylinders."""
    count = len(obstacles)
    radii = [o.radius for o in obstacles]
    where = [(o.centre[0], o.centre[1], 0.5 * height) for o in obstacles]
    shape = p.createCollisionShapeArray(
        [p.GEOM_CYLINDER] * count,
        radii=radii,
        lengths=[height] * count,
        collisionFramePositions=where,
        physicsClientId=client,
    )
    look = -1
    if visual:
        look = p.createVisualShapeArray(
            [p.GEOM_CYLINDER] * count,
            radii=radii,
            lengths=[height] * count,
            visualFramePositions=where,
            rgbaColors=[_OBSTACLE_RGBA] * count,
            physicsClientId=client,
        )
    return _only_robot_touches(
        client, int(p.createMultiBody(0.0, shape, look, physicsClientId=client))
    )


def _only_robot_touches(client: int, body: int) -> int:
    """Put obstacle ``body`` in :data:`OBSTACLE_GROUP`, meeting :data:`ROBOT_GROUP` only."""
    p.setCollisionFilterGroupMask(body, -1, OBSTACLE_GROUP, ROBOT_GROUP, physicsClientId=client)
    return body


def _obstacle(client: int, obs: Obstacle, height: float, *, visual: bool) -> int:
    """A vertical cylinder of mass 0: static, or kinematic when moved by the plant."""
    shape = p.createCollisionShape(
        p.GEOM_CYLINDER, radius=obs.radius, height=height, physicsClientId=client
    )
    look = -1
    if visual:
        look = p.createVisualShape(
            p.GEOM_CYLINDER,
            radius=obs.radius,
            length=height,
            rgbaColor=_OBSTACLE_RGBA,
            physicsClientId=client,
        )
    x, y = obs.centre
    body = int(
        p.createMultiBody(
            0.0, shape, look, basePosition=(x, y, 0.5 * height), physicsClientId=client
        )
    )
    if obs.moving:
        vx, vy = obs.velocity
        p.resetBaseVelocity(body, (vx, vy, 0.0), (0.0, 0.0, 0.0), physicsClientId=client)
    return body


def _robot(client: int, scenario: Scenario, urdf: Path) -> tuple[int, tuple[int, int], int | None]:
    """Load the robot at the start pose; set friction, motors and sleeping.

    Returns the robot's body id, its two motor joints and its rear caster's link.
    """
    spec, phys, start = scenario.robot, scenario.physics, scenario.start
    yaw = (0.0, 0.0, math.sin(0.5 * start.theta), math.cos(0.5 * start.theta))
    robot = p.loadURDF(
        str(urdf),
        basePosition=(start.x, start.y, spec.wheel_radius),
        baseOrientation=yaw,
        # Implicit cylinders: without the flag PyBullet turns URDF cylinders into
        # convex meshes, and polygonal wheels roll bumpily.
        flags=p.URDF_USE_INERTIA_FROM_FILE | p.URDF_USE_IMPLICIT_CYLINDER,
        physicsClientId=client,
    )
    joints = {
        p.getJointInfo(robot, j, physicsClientId=client)[1].decode(): j
        for j in range(p.getNumJoints(robot, physicsClientId=client))
    }
    wheels = (joints["left_wheel_joint"], joints["right_wheel_joint"])
    casters = [j for n, j in joints.items() if n.endswith("caster_joint")]
    geared = []
    if spec.drive == "skid":
        geared = [joints[f"rear_{side}_wheel_joint"] for side in ("left", "right")]
    # The motor's rotor turns with its wheel, gear_ratio times as fast: about the axle
    # the motor wheel carries the rotor's reflected inertia too (PyBullet has no joint
    # armature; the URDF keeps the wheel's own inertia, which the importer checks).
    for link in wheels:
        own = p.getDynamicsInfo(robot, link, physicsClientId=client)[2]
        p.changeDynamics(
            robot,
            link,
            localInertiaDiagonal=(own[0], own[1] + spec.reflected_inertia, own[2]),
            physicsClientId=client,
        )
    for link in (*wheels, *geared):
        p.setCollisionFilterGroupMask(
            robot, link, WHEEL_GROUP, GROUND_GROUP, physicsClientId=client
        )
        p.changeDynamics(
            robot,
            link,
            lateralFriction=phys.wheel_friction,
            rollingFriction=0.0,
            spinningFriction=0.0,
            physicsClientId=client,
        )
    for link in casters:
        p.changeDynamics(
            robot,
            link,
            lateralFriction=phys.caster_friction,
            rollingFriction=0.0,
            spinningFriction=0.0,
            physicsClientId=client,
        )
    # No air drag and no sleeping: the unicycle has neither, and a sleeping body
    # would make the step cost (and the benchmark) depend on the robot's history.
    p.changeDynamics(
        robot,
        -1,
        linearDamping=0.0,
        angularDamping=0.0,
        activationState=p.ACTIVATION_STATE_DISABLE_SLEEPING,
        physicsClientId=client,
    )
    # Off with the default velocity motors (they would hold the wheels with their own
    # force); the motor model drives the wheels through TORQUE_CONTROL.
    p.setJointMotorControlArray(
        robot,
        [*wheels, *geared],
        p.VELOCITY_CONTROL,
        targetVelocities=[0.0] * (len(wheels) + len(geared)),
        forces=[0.0] * (len(wheels) + len(geared)),
        physicsClientId=client,
    )
    # A skid drive has one motor per side: each rear wheel is geared 1:1 to the wheel
    # ahead of it (the Jackal's drive train), so a side turns as one.
    for front, rear in zip(wheels, geared, strict=False):
        gear = p.createConstraint(
            robot,
            front,
            robot,
            rear,
            jointType=p.JOINT_GEAR,
            jointAxis=(0.0, 1.0, 0.0),
            parentFramePosition=(0.0, 0.0, 0.0),
            childFramePosition=(0.0, 0.0, 0.0),
            physicsClientId=client,
        )
        p.changeConstraint(gear, gearRatio=-1.0, maxForce=GEAR_FORCE, physicsClientId=client)
    caster = joints.get("rear_caster_joint")
    return int(robot), (int(wheels[0]), int(wheels[1])), None if caster is None else int(caster)


def closest_clearance(world: World, max_distance: float = 100.0) -> float:
    """Smallest chassis-to-obstacle surface distance from ``getClosestPoints`` [m].

    Negative means penetration. Only the chassis link counts: it is the robot's
    footprint cylinder, so the value matches ``|q - c| - R - footprint_radius``
    while the robot stands upright. ``inf`` without obstacles or when every
    obstacle is farther than ``max_distance`` [m].
    """
    best = math.inf
    for body in dict.fromkeys(world.obstacles):  # each body once, in order
        points = p.getClosestPoints(
            world.robot,
            body,
            max_distance,
            linkIndexA=world.body_link,
            physicsClientId=world.client,
        )
        for point in points:
            best = min(best, float(point[8]))
    return best
