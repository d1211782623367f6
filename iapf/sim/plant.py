"""The plant contract shared by the ideal unicycle and the physics robots (Bullet, MuJoCo).

A plant is reset to a scenario, then stepped by one control period at a time with a
:class:`~iapf.core.control.Command`; after each step it reports a :class:`State`. The one
simulation loop (:func:`iapf.sim.loop.simulate`) drives any plant through this
contract, so an ideal run and a physics run differ only in the plant.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import NamedTuple, Protocol, runtime_checkable

from iapf.core.control import Command
from iapf.core.footprint import Footprint
from iapf.core.kinematics import unicycle_step
from iapf.core.raycast import first_hits
from iapf.sim.limits import CommandLimiter
from iapf.sim.sensing import PoseSensor
from iapf.world.lidar import LidarModel, Scan
from iapf.world.motion import ObstacleMotion
from iapf.world.scenario import Scenario


class State(NamedTuple):
    """What a plant reports after a reset or a step (an immutable record).

    A named tuple rather than a frozen dataclass: one is made every control step,
    and a frozen dataclass's ``__init__`` costs three times as much.

    Attributes
    ----------
    x, y
        Position of the robot's centre [m].
    theta
        Heading (yaw) [rad], in [-π, π).
    t
        Simulation time [s].
    contact
        The robot touches an obstacle.
    fault
        Why the plant can no longer be trusted (tipped over, NaN state, wheel slip),
        or None.
    sensed
        The pose ``(x, y, θ)`` the robot's own sensing reports (odometry, latency),
        which the planner and controller act on; None when it is the true pose.
    """

    x: float
    y: float
    theta: float
    t: float
    contact: bool = False
    fault: str | None = None
    sensed: tuple[float, float, float] | None = None


class Plant(Protocol):
    """Reset, step, state: all the loop needs from a robot model.

    The contract every registered plant keeps (``tests/contracts`` checks it):
    ``reset`` puts the robot at the scenario's start pose at t = 0; each ``step``
    advances t by ``dt``; once ``State.fault`` is set it stays set (a non-finite
    command sets it); the same scenario and commands give the same states; ``close``
    may be called any number of times. A plant is built by its factory in
    :mod:`iapf.sim.registry` and carries the name it is registered under.
    """

    name: str

    def reset(self, scenario: Scenario) -> State:
        """Place the robot at the scenario's start pose at t = 0."""
        ...

    def step(self, command: Command, dt: float) -> State:
        """Apply ``command`` for ``dt`` seconds and return the new state."""
        ...

    @property
    def state(self) -> State:
        """The latest state."""
        ...

    def close(self) -> None:
        """Release any resources (a physics client, say)."""
        ...


@runtime_checkable
class ReportingPlant(Plant, Protocol):
    """A plant with figures of its own for the run record (an optional capability).

    The loop copies :meth:`extras` into the run's record after the last step, one
    column per name (the physics plants report reversals, slip, tilt and torque
    saturation).
    """

    def extras(self) -> Mapping[str, float]:
        """The run's figures so far, by name [units in each name]."""
        ...


class KinematicPlant:
    """The ideal unicycle (Eq. 10), integrated exactly; contact from the footprint geometry.

    Its only fault is a non-finite command. It is fed the command limited as every
    plant limits it (:class:`iapf.sim.limits.CommandLimiter`, limits from the robot
    spec), so an ideal run asks nothing of the robot that a physics run could not give.
    It senses its pose as the physics plants do (:class:`iapf.sim.sensing.PoseSensor`:
    odometry from its exact wheel rotations, noise, latency), so an ideal twin differs
    from a physics run by the contact dynamics only.
    """

    name = "kinematic"

    def __init__(self) -> None:
        self._state = State(0.0, 0.0, 0.0, 0.0)
        self._motion = ObstacleMotion.of([], [], [])
        self._footprint = Footprint(0.0)
        self._limiter: CommandLimiter | None = None
        self._sensor: PoseSensor | None = None
        self._lidar: LidarModel | None = None
        self._seen = self._motion
        self._wheels = (0.0, 0.0)  # wheel angles [rad], for odometry
        self._radius = self._half_track = 0.0

    def reset(self, scenario: Scenario) -> State:
        self._motion = scenario.motion
        robot = scenario.robot
        self._footprint = robot.footprint
        self._limiter = CommandLimiter(robot)
        self._radius, self._half_track = float(robot.wheel_radius), 0.5 * float(robot.track)
        self._lidar = LidarModel(scenario.lidar, robot)
        # The cylinders are physics.obstacle_height tall: a laser above them sees none.
        self._seen = ObstacleMotion.of([], [], [])
        if self._lidar.height < scenario.physics.obstacle_height:
            self._seen = self._motion
        start = scenario.start
        self._state = self._with_contact(start.x, start.y, start.theta, 0.0)
        self._wheels = (0.0, 0.0)
        sensor = PoseSensor(scenario.physics, robot, scenario.simulation.dt)
        self._sensor = sensor if sensor.active else None
        if self._sensor is not None:
            pose = (start.x, start.y, start.theta)
            self._state = self._state._replace(sensed=self._sensor.reset(pose, self._wheels))
        return self._state

    def step(self, command: Command, dt: float) -> State:
        s = self._state
        if s.fault is not None:  # a fault stays set, as in every plant
            return s
        if not (math.isfinite(command.v) and math.isfinite(command.omega)):
            self._state = State(s.x, s.y, s.theta, s.t + dt, fault="non-finite command")
            return self._state
        if self._limiter is not None:
            command = self._limiter(command, dt)
        x, y, theta = unicycle_step(s.x, s.y, s.theta, command.v, command.omega, dt)
        self._state = self._with_contact(x, y, theta, s.t + dt)
        if self._sensor is not None:
            turn = command.omega * self._half_track
            left, right = self._wheels
            self._wheels = (
                left + (command.v - turn) * dt / self._radius,
                right + (command.v + turn) * dt / self._radius,
            )
            sensed = self._sensor.update((x, y, theta), self._wheels)
            self._state = self._state._replace(sensed=sensed)
        return self._state

    @property
    def state(self) -> State:
        return self._state

    def close(self) -> None:
        self._motion = ObstacleMotion.of([], [], [])

    def extras(self) -> dict[str, float]:
        """Per-run figures for the run record: ``reversals`` of the applied v, and the
        odometry drift when the pose is dead-reckoned."""
        count = 0 if self._limiter is None else self._limiter.reversals
        sensing = {} if self._sensor is None else self._sensor.extras()
        return sensing | {"reversals": float(count)}

    def scan(self) -> Scan:
        """The laser's scan now: each beam's first circle, found analytically (vectorised)."""
        lidar = self._lidar
        if lidar is None:
            raise RuntimeError("scan() before reset()")
        s = self._state
        origin = lidar.origin(s.x, s.y, s.theta)
        hits = first_hits(
            (origin[0], origin[1]),
            lidar.angles + origin[2],
            self._seen.positions(s.t),
            self._seen.radii,
            lidar.params.range_max,
        )
        return lidar.finish(hits, s.t, origin)

    def _with_contact(self, x: float, y: float, theta: float, t: float) -> State:
        return State(x, y, theta, t, self._motion.touches(self._footprint, x, y, theta, t))
