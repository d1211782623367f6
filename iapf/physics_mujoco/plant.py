"""The MuJoCo plant: the same robot spec, limiter, wheel mapper and motor model as Bullet.

Each control step: the command is limited (:class:`iapf.sim.limits.CommandLimiter`),
mapped to wheel speed references (:class:`iapf.sim.wheels.WheelMapper`), and for each
physics step the wheel drives (:class:`iapf.drive.motor.WheelDrives`) update their
torques every ``driver_period`` into the two torque actuators, with the spec's rolling
resistance (:class:`iapf.drive.rolling.RollingResistance`: wheel torques, and a force on
the rear caster through ``xfrc_applied``) added, moving obstacles are
placed with their velocity, and ``mj_step`` runs. Then the pose is read from the free
joint (its frame is the axle midpoint), contacts are scanned once, and the same faults
as the bullet plant are checked. Nothing raises out of :meth:`MujocoPlant.step`.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np

from iapf.core.closing import Closing
from iapf.core.control import Command
from iapf.drive.engine import FaultSafeStep
from iapf.drive.motor import WheelDrives
from iapf.drive.rolling import HeldTorque, RollingResistance
from iapf.drive.timing import substeps
from iapf.physics_mujoco.lidar import mujoco_scan
from iapf.physics_mujoco.mjcf import render_mjcf
from iapf.sim.limits import CommandLimiter
from iapf.sim.plant import State
from iapf.sim.sensing import PoseSensor
from iapf.sim.wheels import WheelMapper, skid_slip
from iapf.world.lidar import LidarModel, Scan
from iapf.world.scenario import Scenario


class MujocoPlant(FaultSafeStep, Closing):
    """The robot in MuJoCo, behind the :class:`iapf.sim.plant.Plant` contract."""

    name = "mujoco"

    def __init__(self) -> None:
        self._model: mujoco.MjModel | None = None
        self._data: mujoco.MjData | None = None
        self._scenario: Scenario | None = None
        self._state = State(0.0, 0.0, 0.0, 0.0)
        self._limiter: CommandLimiter | None = None
        self._mapper: WheelMapper | None = None
        self._drives: WheelDrives | HeldTorque | None = None
        self._rolling: RollingResistance | None = None
        #: Body id of the rear caster whose rolling resistance is applied (-1: none).
        self._caster_body = -1
        #: Scratch buffer for ``mj_objectVelocity`` (read at once, never kept).
        self._velocity = np.zeros(6)
        self._sensor: PoseSensor | None = None
        self._wheel_q = (0, 0)
        self._per_tick = 1
        self._count = 1
        self._steps = 0
        self._targets = (0.0, 0.0)
        self._wheel_dofs = (0, 0)
        self._robot_geoms: frozenset[int] = frozenset()
        self._obstacle_geoms: frozenset[int] = frozenset()
        #: (qpos x, qpos y, dof x, dof y, velocity x, velocity y) per moving obstacle.
        self._moving: list[tuple[int, int, int, int, float, float]] = []
        self._free_q = 0
        self._free_v = 0
        self._slip_since: float | None = None
        self.peak_slip = 0.0
        self.peak_skid = 0.0
        self.min_cos_tilt = 1.0
        #: Wheel torques of each physics step, kept for the benchmark's replay.
        self.torque_log: list[tuple[float, float]] | None = None
        self._lidar: LidarModel | None = None

    # -- the plant contract -------------------------------------------------------

    def reset(self, scenario: Scenario) -> State:
        """Build the scenario's world and place the robot at the start pose, t = 0."""
        physics_dt = scenario.physics.physics_dt
        self._count = substeps(scenario.simulation.dt, physics_dt)
        model = mujoco.MjModel.from_xml_string(render_mjcf(scenario))
        self._model, self._data, self._scenario = model, mujoco.MjData(model), scenario
        spec = scenario.robot
        self._limiter = CommandLimiter(spec)
        self._mapper = WheelMapper(spec)
        self._per_tick = max(1, round(spec.driver_period / physics_dt))
        self._drives = WheelDrives(spec, self._per_tick * physics_dt)
        self._rolling = RollingResistance(spec, scenario.physics.gravity)
        self._targets = (0.0, 0.0)
        self._steps = 0
        self._ids(model, scenario)
        self._slip_since = None
        self.peak_slip = self.peak_skid = 0.0
        self.min_cos_tilt = 1.0
        if self.torque_log is not None:
            self.torque_log = []
        mujoco.mj_forward(model, self._data)
        start = scenario.start
        state = self._sample(0.0, State(start.x, start.y, start.theta, 0.0))
        sensor = PoseSensor(scenario.physics, spec, scenario.simulation.dt)
        self._sensor = sensor if sensor.active else None
        if self._sensor is not None:
            pose = (state.x, state.y, state.theta)
            state = state._replace(sensed=self._sensor.reset(pose, self._wheel_angles()))
        self._lidar = LidarModel(scenario.lidar, spec)
        self._state = state
        return self._state

    def scan(self) -> Scan:
        """The laser's scan now (:func:`iapf.physics_mujoco.lidar.mujoco_scan`)."""
        if self._model is None or self._data is None or self._lidar is None:
            raise RuntimeError("scan() before reset()")
        s = self._state
        return mujoco_scan(self._model, self._data, self._lidar, (s.x, s.y, s.theta), s.t)

    def close(self) -> None:
        """Drop the model and data."""
        self._model = None
        self._data = None

    # -- extras -------------------------------------------------------------------

    @property
    def physics_steps(self) -> int:
        """Physics steps taken since the last reset."""
        return self._steps

    @property
    def peak_tilt(self) -> float:
        """Largest tilt from upright sampled so far [rad]."""
        return math.acos(max(-1.0, min(1.0, self.min_cos_tilt)))

    def extras(self) -> dict[str, float]:
        """Per-run figures for the run record, as the bullet plant names them."""
        drives, limiter = self._drives, self._limiter
        sensing = {} if self._sensor is None else self._sensor.extras()
        return sensing | {
            "slip_peak_mps": self.peak_slip,
            "skid_peak_mps": self.peak_skid,
            "tilt_peak_rad": self.peak_tilt,
            "torque_saturated_fraction": 0.0 if drives is None else drives.saturated_fraction,
            "reversals": 0.0 if limiter is None else float(limiter.reversals),
        }

    def apply_torques(self, torques: tuple[float, float] | list[float]) -> None:
        """Set the two wheel actuators' torques [N·m]."""
        assert self._data is not None
        self._data.ctrl[0], self._data.ctrl[1] = torques[0], torques[1]

    def raw_step(self, count: int = 1) -> None:
        """``count`` bare physics steps in one ``mj_step`` call (for the benchmark)."""
        mujoco.mj_step(self._model, self._data, count)

    def coast_down(self, speed: float, dt: float, steps: int, torque: float = 0.0) -> list[float]:
        """Set the robot rolling straight at ``speed`` [m/s], hold both motors at
        ``torque`` [N·m] (0: switched off) and return its forward speed [m/s] after each
        of ``steps`` control steps of ``dt`` [s] (after :meth:`reset`; the run's motor
        figures are lost)."""
        model, data, scenario = self._model, self._data, self._scenario
        assert model is not None
        assert data is not None
        assert scenario is not None
        v, heading = self._free_v, self._state.theta
        data.qvel[v : v + 6] = (speed * math.cos(heading), speed * math.sin(heading), 0, 0, 0, 0)
        spin = speed / scenario.robot.wheel_radius
        for dof in self._wheel_dofs:
            data.qvel[dof] = spin
        mujoco.mj_forward(model, data)
        self._drives = HeldTorque(torque)
        speeds = []
        for _ in range(steps):
            theta = self.step(Command(0.0, 0.0), dt).theta
            vx, vy = float(data.qvel[v]), float(data.qvel[v + 1])
            speeds.append(vx * math.cos(theta) + vy * math.sin(theta))
        return speeds

    # -- internals ------------------------------------------------------------------

    def _ids(self, model: mujoco.MjModel, scenario: Scenario) -> None:
        def joint_dof(name: str) -> int:
            return int(model.jnt_dofadr[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name)])

        self._wheel_dofs = (joint_dof("left_wheel_joint"), joint_dof("right_wheel_joint"))
        joint = mujoco.mjtObj.mjOBJ_JOINT
        left = int(model.jnt_qposadr[mujoco.mj_name2id(model, joint, "left_wheel_joint")])
        right = int(model.jnt_qposadr[mujoco.mj_name2id(model, joint, "right_wheel_joint")])
        self._wheel_q = (left, right)
        free = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, "robot_free")
        self._free_q, self._free_v = int(model.jnt_qposadr[free]), int(model.jnt_dofadr[free])
        parts = ("rear_caster", "front_caster") if scenario.robot.drive != "skid" else ()
        wheels = tuple(f"{name}_wheel" for name, _, _ in scenario.robot.wheel_offsets)
        robot_names = ("chassis", *parts, *wheels)
        geom = mujoco.mjtObj.mjOBJ_GEOM
        self._robot_geoms = frozenset(mujoco.mj_name2id(model, geom, n) for n in robot_names)
        self._caster_body = (
            mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "rear_caster") if parts else -1
        )
        self._obstacle_geoms = frozenset(
            mujoco.mj_name2id(model, geom, f"obstacle{k}") for k in range(len(scenario.obstacles))
        )
        self._moving = []
        for k, obs in enumerate(scenario.obstacles):
            if obs.moving:
                jx = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, f"obstacle{k}_x")
                jy = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, f"obstacle{k}_y")
                # Slide joints' qpos is the offset from the body's start position.
                qx, qy = int(model.jnt_qposadr[jx]), int(model.jnt_qposadr[jy])
                dx, dy = int(model.jnt_dofadr[jx]), int(model.jnt_dofadr[jy])
                self._moving.append((qx, qy, dx, dy, *obs.velocity))

    def _advance(self, command: Command, dt: float, t_next: float) -> State:
        last = self._state
        if not (math.isfinite(command.v) and math.isfinite(command.omega)):
            return State(last.x, last.y, last.theta, t_next, fault="non-finite command")
        model, data = self._model, self._data
        limiter, mapper, drives = self._limiter, self._mapper, self._drives
        rolling = self._rolling
        assert rolling is not None
        caster = self._caster_body if rolling.caster_force > 0.0 else -1
        assert model is not None
        assert data is not None
        assert limiter is not None
        assert mapper is not None
        assert drives is not None
        count = self._count if abs(dt - model.opt.timestep * self._count) < 1e-12 else None
        if count is None:
            count = substeps(dt, float(model.opt.timestep))
        applied = limiter(command, dt)
        wheels = mapper.to_wheels(applied.v, applied.omega)
        targets = (wheels.left, wheels.right)
        qvel, ctrl, step = data.qvel, data.ctrl, mujoco.mj_step
        dl, dr = self._wheel_dofs
        h, log, per_tick, moving = dt / count, self.torque_log, self._per_tick, self._moving
        update, resist = drives.update, rolling.wheel_torques
        phase = self._steps % per_tick  # steps since the last driver tick
        k = 0
        while k < count:
            if phase == 0:  # a driver tick; MuJoCo keeps ctrl until changed
                speeds = (float(qvel[dl]), float(qvel[dr]))
                ctrl[0], ctrl[1] = resist(update(targets, speeds), speeds)
                if caster >= 0:
                    self._push_caster(model, data, caster, rolling)
            # Steps up to the next driver tick share one torque.
            run = per_tick - phase
            if run > count - k:
                run = count - k
            if moving:
                run = 1  # obstacles are placed before every step
                self._place_obstacles(last.t + (k + 1) * h, data)
            step(model, data, run)
            if log is not None:
                log.extend([(float(ctrl[0]), float(ctrl[1]))] * run)
            k += run
            phase = (phase + run) % per_tick
        self._steps += count
        state = self._sample(t_next, last)
        if self._sensor is None:
            return state
        pose = (state.x, state.y, state.theta)
        return state._replace(sensed=self._sensor.update(pose, self._wheel_angles()))

    def _push_caster(
        self, model: mujoco.MjModel, data: mujoco.MjData, body: int, rolling: RollingResistance
    ) -> None:
        """The rear caster's rolling resistance, applied at its contact point until the
        next driver tick (``xfrc_applied`` acts at the body's centre: the caster ball's
        centre, so the offset to the contact adds a torque)."""
        velocity = self._velocity
        # (angular, linear) at the ball's centre, in the world frame.
        mujoco.mj_objectVelocity(model, data, mujoco.mjtObj.mjOBJ_BODY, body, velocity, 0)
        fx, fy = rolling.caster(float(velocity[3]), float(velocity[4]))
        depth = rolling.caster_height
        # Torque of (fx, fy, 0) at (0, 0, -depth) from the centre.
        data.xfrc_applied[body] = (fx, fy, 0.0, depth * fy, -depth * fx, 0.0)

    def _wheel_angles(self) -> tuple[float, float]:
        """The wheel encoders: joint angles [rad]."""
        assert self._data is not None
        ql, qr = self._wheel_q
        return float(self._data.qpos[ql]), float(self._data.qpos[qr])

    def _place_obstacles(self, t: float, data: mujoco.MjData) -> None:
        """Each moving obstacle where it is at the end of the coming step, with its velocity."""
        for qx, qy, dx, dy, vx, vy in self._moving:
            data.qpos[qx], data.qpos[qy] = vx * t, vy * t
            data.qvel[dx], data.qvel[dy] = vx, vy

    def _sample(self, t: float, last: State) -> State:
        data, scenario = self._data, self._scenario
        assert data is not None
        assert scenario is not None
        q = self._free_q
        x, y = float(data.qpos[q]), float(data.qpos[q + 1])
        qw, qx, qy, qz = (float(v) for v in data.qpos[q + 3 : q + 7])
        theta = math.atan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz))
        if not math.isfinite(x + y + theta + qw):
            return State(last.x, last.y, last.theta, t, fault=f"non-finite state at t = {t:.3f} s")
        contact = self._touching(data)
        phys = scenario.physics
        cos_tilt = 1.0 - 2.0 * (qx * qx + qy * qy)
        self.min_cos_tilt = min(self.min_cos_tilt, cos_tilt)
        if cos_tilt < math.cos(phys.tip_angle):
            tilt = math.acos(max(-1.0, cos_tilt))
            message = f"tipped over: tilt {tilt:.3f} rad > tip_angle {phys.tip_angle:g} rad"
            return State(x, y, theta, t, contact, f"{message} at t = {t:.3f} s")
        return State(x, y, theta, t, contact, self._slipping(data, theta, t))

    def _touching(self, data: mujoco.MjData) -> bool:
        robot, obstacles = self._robot_geoms, self._obstacle_geoms
        for k in range(data.ncon):
            c = data.contact[k]
            a, b = int(c.geom1), int(c.geom2)
            hit = (a in robot and b in obstacles) or (b in robot and a in obstacles)
            if hit and c.dist <= 0.0:
                return True
        return False

    def _slipping(self, data: mujoco.MjData, theta: float, t: float) -> str | None:
        scenario = self._scenario
        assert scenario is not None
        spec, phys = scenario.robot, scenario.physics
        # Free joint: linear velocity in the world frame, angular in the body frame.
        v = self._free_v
        vx, vy = float(data.qvel[v]), float(data.qvel[v + 1])
        wz = float(data.qvel[v + 5])
        cos_t, sin_t = math.cos(theta), math.sin(theta)
        forward, skid = vx * cos_t + vy * sin_t, abs(-vx * sin_t + vy * cos_t)
        self.peak_skid = max(self.peak_skid, skid)
        dl, dr = self._wheel_dofs
        half, radius = 0.5 * spec.track, spec.wheel_radius
        if spec.drive == "skid":
            slip = skid_slip(radius, float(data.qvel[dl]), float(data.qvel[dr]), forward)
        else:
            slip = max(
                abs(float(data.qvel[dl]) * radius - (forward - wz * half)),
                abs(float(data.qvel[dr]) * radius - (forward + wz * half)),
            )
        self.peak_slip = max(self.peak_slip, slip)
        if slip <= phys.slip_threshold:
            self._slip_since = None
            return None
        if self._slip_since is None:
            self._slip_since = t
        lasted = t - self._slip_since
        if lasted + 1e-9 < phys.slip_duration:
            return None
        return (
            f"wheel slip {slip:.3f} m/s past slip_threshold {phys.slip_threshold:g} m/s "
            f"for {lasted:.2f} s (slip_duration {phys.slip_duration:g} s) at t = {t:.3f} s"
        )
