"""The PyBullet plant: the planner's (v, ω) drive a URDF differential-drive robot.

Each control step: the command is limited as on every plant
(:class:`iapf.sim.limits.CommandLimiter`), the wheel-speed mapper turns it into wheel
speed references; every ``RobotSpec.driver_period`` the wheel drives
(:class:`iapf.drive.motor.WheelDrives`: PI loop, torque-speed envelope, torque lag)
read the wheel speeds and update their torques, to which the spec's rolling
resistance (:class:`iapf.drive.rolling.RollingResistance`) adds its wheel torques and
its force on the rear caster; they are applied through ``TORQUE_CONTROL`` (and
``applyExternalForce``) and held over the tick: one ``stepSimulation`` call per tick runs
its physics steps as Bullet substeps (one call per physics step when the control
period is not whole ticks);
moving obstacles are kinematic bodies carried along by their velocity. Then the
pose and wheel speeds are read back once (the next step's first driver tick uses
those wheel speeds), contacts are queried with the obstacles near enough to touch,
and the fault checks run once (:class:`~iapf.physics.readback.Readback`).
Nothing raises out of :meth:`BulletPlant.step`: a simulator error, a non-finite
command or state, tipping or sustained wheel slip becomes ``State.fault``, which
the loop reports as reason ``fault``.
"""

from __future__ import annotations

import math
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pybullet as p
from numpy.typing import NDArray

from iapf.core.closing import Closing
from iapf.core.control import Command
from iapf.core.errors import IapfError
from iapf.drive.engine import FaultSafeStep
from iapf.drive.motor import WheelDrives
from iapf.drive.rolling import HeldTorque, RollingResistance
from iapf.drive.timing import PhysicsRateError, substeps
from iapf.physics.camera import CameraView, chase_view, dress_world, render_frame
from iapf.physics.lidar import BulletLaser
from iapf.physics.readback import Readback
from iapf.physics.urdf import committed_urdf_path, render_urdf
from iapf.physics.world import IDENTITY, World, build_world, closest_clearance, configure
from iapf.sim.limits import CommandLimiter
from iapf.sim.plant import State
from iapf.sim.sensing import PoseSensor
from iapf.sim.wheels import WheelMapper
from iapf.world.lidar import LidarModel, Scan
from iapf.world.robot import RobotSpec
from iapf.world.scenario import Scenario


@dataclass(frozen=True, slots=True)
class PlantDiagnostics:
    """What a physics run did to the robot, for reports.

    Attributes
    ----------
    peak_slip_m_s
        Largest wheel slip sampled at a control step [m/s].
    peak_tilt_rad
        Largest tilt of the chassis from upright sampled at a control step [rad].
    physics_steps
        Physics steps taken since the last reset.
    peak_skid_m_s
        Largest sideways speed of the axle sampled at a control step [m/s].
    torque_saturated_fraction
        Share of driver ticks in which a motor's request hit its torque envelope.
    reversals
        Sign changes of the applied linear speed.
    """

    peak_slip_m_s: float
    peak_tilt_rad: float
    physics_steps: int
    peak_skid_m_s: float = 0.0
    torque_saturated_fraction: float = 0.0
    reversals: int = 0

    def extras(self) -> dict[str, float]:
        """The per-run physics figures, named as the run record's columns."""
        return {
            "slip_peak_mps": self.peak_slip_m_s,
            "skid_peak_mps": self.peak_skid_m_s,
            "tilt_peak_rad": self.peak_tilt_rad,
            "torque_saturated_fraction": self.torque_saturated_fraction,
            "reversals": float(self.reversals),
        }


class BulletPlant(FaultSafeStep, Closing):
    """The robot in PyBullet, behind the :class:`iapf.sim.plant.Plant` contract.

    Parameters
    ----------
    gui
        Open PyBullet's window instead of the headless DIRECT client (needs a display).
    camera
        Build visual shapes so :meth:`render_frame` can draw the obstacles (headless).
    """

    name = "bullet"

    def __init__(self, *, gui: bool = False, camera: bool = False) -> None:
        self.gui = gui
        self.camera = camera
        self._view: CameraView | None = None
        self._client: int | None = None
        self._world: World | None = None
        self._scenario: Scenario | None = None
        self._mapper: WheelMapper | None = None
        self._limiter: CommandLimiter | None = None
        self._drives: WheelDrives | HeldTorque | None = None
        self._rolling: RollingResistance | None = None
        self._sensor: PoseSensor | None = None
        self._per_tick = 1
        self._per_call = 1
        #: Wheel torques of each stepSimulation call, kept for the benchmark's replay.
        self.torque_log: list[tuple[float, float]] | None = None
        self._readback: Readback | None = None
        self._urdf_dir: tempfile.TemporaryDirectory[str] | None = None
        self._state = State(0.0, 0.0, 0.0, 0.0)
        self._substeps: dict[float, int] = {}
        self._physics_steps = 0
        self._targets = (0.0, 0.0)
        self._lidar: LidarModel | None = None
        self._laser: BulletLaser | None = None

    # -- the plant contract -------------------------------------------------------

    def reset(self, scenario: Scenario) -> State:
        """Build the scenario's world and place the robot at the start pose, t = 0.

        Raises
        ------
        PhysicsRateError
            If ``simulation.dt`` is not a whole multiple of ``physics.physics_dt``.
        """
        physics_dt = scenario.physics.physics_dt
        count = substeps(scenario.simulation.dt, physics_dt)
        self._substeps = {scenario.simulation.dt: count}
        self._per_tick = max(1, round(scenario.robot.driver_period / physics_dt))
        # One stepSimulation call per driver tick when the control period is whole
        # ticks (Bullet substeps inside it): the driver holds its torque over the
        # tick anyway, and one call instead of several saves the per-call overhead.
        self._per_call = math.gcd(self._per_tick, count)
        client = self._connect()
        configure(client, scenario, physics_dt, self._per_call)
        world = build_world(
            client, scenario, self._urdf_for(scenario.robot), visual=self.gui or self.camera
        )
        if self.camera:
            goal = scenario.goal
            dress_world(world, (goal.x, goal.y), scenario.controller.goal_tolerance)
        self._world, self._scenario = world, scenario
        self._mapper = WheelMapper(scenario.robot)
        self._limiter = CommandLimiter(scenario.robot)
        self._drives = WheelDrives(scenario.robot, self._per_tick * physics_dt)
        self._rolling = RollingResistance(scenario.robot, scenario.physics.gravity)
        self._targets = (0.0, 0.0)
        if self.torque_log is not None:
            self.torque_log = []
        self._readback = Readback(world, scenario)
        self._physics_steps = 0
        start = scenario.start
        state = self._readback.sample(0.0, State(start.x, start.y, start.theta, 0.0))
        sensor = PoseSensor(scenario.physics, scenario.robot, scenario.simulation.dt)
        self._sensor = sensor if sensor.active else None
        if self._sensor is not None:
            pose = (state.x, state.y, state.theta)
            state = state._replace(sensed=self._sensor.reset(pose, self._readback.wheel_angles))
        self._lidar = LidarModel(scenario.lidar, scenario.robot)
        self._close_laser()
        self._state = state
        return self._state

    def scan(self) -> Scan:
        """The laser's scan now (:class:`iapf.physics.lidar.BulletLaser`, built at the
        run's first scan)."""
        if self._lidar is None or self._scenario is None:
            raise RuntimeError("scan() before reset()")
        if self._laser is None:
            self._laser = BulletLaser(self.world, self._scenario, self._lidar)
        s = self._state
        return self._laser.scan((s.x, s.y, s.theta), s.t)

    def _close_laser(self) -> None:
        if self._laser is not None:
            self._laser.close()
        self._laser = None

    def close(self) -> None:
        """Disconnect the physics client and remove any rendered URDF."""
        self._close_laser()
        if self._client is not None:
            p.disconnect(physicsClientId=self._client)
        self._client = None
        self._world = None
        self._readback = None
        if self._urdf_dir is not None:
            self._urdf_dir.cleanup()
            self._urdf_dir = None

    # -- extras beyond the contract -------------------------------------------------

    @property
    def world(self) -> World:
        """Ids of the current world (after :meth:`reset`)."""
        if self._world is None:
            raise RuntimeError("reset() first")
        return self._world

    @property
    def physics_steps(self) -> int:
        """Physics steps taken since the last reset."""
        return self._physics_steps

    @property
    def diagnostics(self) -> PlantDiagnostics:
        """Peak slip, skid and tilt, torque saturation, reversals and physics steps."""
        if self._readback is None or self._drives is None or self._limiter is None:
            return PlantDiagnostics(0.0, 0.0, self._physics_steps)
        rb = self._readback
        return PlantDiagnostics(
            rb.peak_slip,
            rb.peak_tilt,
            self._physics_steps,
            rb.peak_skid,
            self._drives.saturated_fraction,
            self._limiter.reversals,
        )

    def extras(self) -> dict[str, float]:
        """Per-run figures for the run record (see :meth:`PlantDiagnostics.extras`),
        and the odometry drift when the pose comes from odometry."""
        sensing = {} if self._sensor is None else self._sensor.extras()
        return {**self.diagnostics.extras(), **sensing}

    def clearance(self) -> float:
        """Chassis-to-obstacle surface distance now, from ``getClosestPoints`` [m]."""
        return closest_clearance(self.world)

    def render_frame(self, width: int = 320, height: int = 240) -> NDArray[np.uint8]:
        """An RGB camera image of the world now, shape (height, width, 3), headless.

        The camera follows the robot (:mod:`iapf.physics.camera`); obstacles
        appear only when the plant was made with ``camera=True``.
        """
        view = self._view
        if view is None or (view.width, view.height) != (width, height):
            view = self._view = chase_view(self.world.client, width, height)
        return render_frame(self.world, view)

    def drive(self, command: Command, dt: float) -> None:
        """Limit ``command`` for the next ``dt`` [s] and set the wheel speed references."""
        limiter, mapper = self._limiter, self._mapper
        assert limiter is not None
        assert mapper is not None
        applied = limiter(command, dt)
        wheels = mapper.to_wheels(applied.v, applied.omega)
        self._targets = (wheels.left, wheels.right)

    def apply_torques(self, torques: tuple[float, float] | list[float]) -> None:
        """Set the two wheel joints' torques [N·m] for the coming physics step."""
        world = self.world
        p.setJointMotorControlArray(
            world.robot,
            world.wheels,
            p.TORQUE_CONTROL,
            forces=torques,
            physicsClientId=world.client,
        )

    def coast_down(self, speed: float, dt: float, steps: int, torque: float = 0.0) -> list[float]:
        """Set the robot rolling straight at ``speed`` [m/s], hold both motors at
        ``torque`` [N·m] (0: switched off) and return its forward speed [m/s] after each
        of ``steps`` control steps of ``dt`` [s] (after :meth:`reset`; the run's motor
        figures are lost)."""
        world = self.world
        client, robot = world.client, world.robot
        heading = self._state.theta
        forward = (math.cos(heading), math.sin(heading), 0.0)
        p.resetBaseVelocity(
            robot, [speed * c for c in forward], (0.0, 0.0, 0.0), physicsClientId=client
        )
        assert self._scenario is not None
        spin = speed / self._scenario.robot.wheel_radius
        for joint in world.wheels:
            angle = p.getJointState(robot, joint, physicsClientId=client)[0]
            p.resetJointState(robot, joint, angle, spin, physicsClientId=client)
        readback = self._readback
        assert readback is not None
        readback.wheel_speeds = (spin, spin)
        self._drives = HeldTorque(torque)
        speeds, advance = [], self.step  # the plant's own step, not Bullet's
        for _ in range(steps):
            state = advance(Command(0.0, 0.0), dt)
            velocity = p.getBaseVelocity(robot, physicsClientId=client)[0]
            speeds.append(velocity[0] * math.cos(state.theta) + velocity[1] * math.sin(state.theta))
        return speeds

    # -- internals ------------------------------------------------------------------

    def _place_moving(self, t: float) -> None:
        """Put each moving obstacle where it is at ``t`` [s], moving at its velocity.

        Bullet carries a mass-0 body along its velocity through the physics steps (a
        kinematic body: contacts see that velocity, nothing pushes it), so placing it
        once a control step only removes round-off. Placing resets the velocity, so it
        is set again after.
        """
        world = self.world
        if not world.moving:
            return
        client, z = world.client, world.half_height
        centres, velocities = world.motion.position_tuples(t), world.motion.velocities.tolist()
        for body, index in world.moving:
            ox, oy = centres[index]
            vx, vy = velocities[index]
            p.resetBasePositionAndOrientation(body, (ox, oy, z), IDENTITY, physicsClientId=client)
            p.resetBaseVelocity(body, (vx, vy, 0.0), (0.0, 0.0, 0.0), physicsClientId=client)

    def _connect(self) -> int:
        if self._client is None:
            client = int(p.connect(p.GUI if self.gui else p.DIRECT))
            if client < 0:
                raise IapfError("could not connect to PyBullet (is a display available for --gui?)")
            self._client = client
        return self._client

    def _urdf_for(self, spec: RobotSpec) -> Path:
        """The committed URDF when it matches ``spec``; else a freshly rendered one."""
        text = render_urdf(spec)
        committed = committed_urdf_path(spec)
        if committed.is_file() and committed.read_text(encoding="utf-8") == text:
            return committed
        if self._urdf_dir is None:
            self._urdf_dir = tempfile.TemporaryDirectory(prefix="iapf-urdf-")
        path = Path(self._urdf_dir.name) / f"{spec.name}.urdf"
        path.write_text(text, encoding="utf-8")
        return path

    def _caster_push(
        self, caster: int
    ) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
        """The rear caster's rolling resistance now: force and its contact point (world)."""
        world, rolling = self.world, self._rolling
        assert rolling is not None
        link = p.getLinkState(
            world.robot, caster, computeLinkVelocity=1, physicsClientId=world.client
        )
        (x, y, z), velocity = link[0], link[6]
        fx, fy = rolling.caster(velocity[0], velocity[1])
        return (fx, fy, 0.0), (x, y, z - rolling.caster_height)

    def _advance(self, command: Command, dt: float, t_next: float) -> State:
        last = self._state
        if not (math.isfinite(command.v) and math.isfinite(command.omega)):
            return State(last.x, last.y, last.theta, t_next, fault="non-finite command")
        count = self._substeps.get(dt)
        if count is None:
            assert self._scenario is not None
            count = self._substeps[dt] = substeps(dt, self._scenario.physics.physics_dt)
        self.drive(command, dt)
        world = self.world
        client, step = world.client, p.stepSimulation
        drives, targets, log = self._drives, self._targets, self.torque_log
        assert drives is not None
        robot, wheels, joints = world.robot, world.wheels, p.getJointStates
        torque, control = p.TORQUE_CONTROL, p.setJointMotorControlArray
        self._place_moving(last.t)
        per_call, forces, update = self._per_call, drives.torque, drives.update
        rolling = self._rolling
        assert rolling is not None
        resist = rolling.wheel_torques
        caster = world.rear_caster if rolling.caster_force > 0.0 else None
        push: tuple[tuple[float, float, float], tuple[float, float, float]] | None = None
        external, frame = p.applyExternalForce, p.WORLD_FRAME
        if count % per_call:
            raise PhysicsRateError(
                f"a step of {dt:g} s is not a whole number of driver ticks "
                f"({per_call} physics steps each)"
            )
        per_tick = self._per_tick // per_call  # calls per driver tick
        phase = (self._physics_steps // per_call) % per_tick
        readback = self._readback
        assert readback is not None
        # The read-back measured the wheel speeds after the last call and nothing has
        # stepped since: the step's first tick uses that measurement.
        speeds: tuple[float, float] | None = readback.wheel_speeds
        for _ in range(count // per_call):
            if phase == 0:  # a driver tick
                if speeds is None:
                    left, right = joints(robot, wheels, physicsClientId=client)
                    speeds = (left[1], right[1])
                forces = resist(update(targets, speeds), speeds)
                if caster is not None:
                    push = self._caster_push(caster)
                speeds = None
            phase = phase + 1 if phase + 1 < per_tick else 0
            # Bullet clears joint torques after each call: set them every call.
            control(robot, wheels, torque, forces=forces, physicsClientId=client)
            if push is not None:  # cleared after each call, like the torques
                external(robot, caster, push[0], push[1], frame, physicsClientId=client)
            if log is not None:
                log.append((forces[0], forces[1]))
            step(physicsClientId=client)
        self._physics_steps += count
        state = readback.sample(t_next, last)
        if self._sensor is None:
            return state
        pose = (state.x, state.y, state.theta)
        return state._replace(sensed=self._sensor.update(pose, readback.wheel_angles))
