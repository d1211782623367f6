"""The one simulation loop: planner -> controller -> plant, until a termination reason."""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import cast

import numpy as np
from numpy.typing import NDArray

from iapf.core.control import Command, ControllerParams, polar_law
from iapf.core.errors import IapfError
from iapf.core.numerics import SCALAR
from iapf.core.planning import CommandPlanner, ForcePlanner, Planner, Pose
from iapf.sim.laser_sight import LaserSight, ScanLog
from iapf.sim.metrics import Metrics, compute_metrics
from iapf.sim.plant import Plant, ReportingPlant
from iapf.sim.record import RunRecord
from iapf.sim.registry import make_planner
from iapf.sim.scanning import scanning
from iapf.sim.termination import (
    RUNNING,
    Limits,
    Reason,
    StuckWatch,
    describe,
    finite_pose,
    reason_code,
)
from iapf.world.motion import ObstacleMotion
from iapf.world.scenario import Scenario


@dataclass(frozen=True)
class Trajectory:
    """Sampled run, one row per control step (S+1 samples including the start).

    Attributes
    ----------
    t
        Time [s], shape (S+1,).
    x, y, theta
        Pose [m], [m], [rad], shape (S+1,).
    v, omega
        Command applied from each sample to the next [m/s], [rad/s], shape (S+1,);
        the last is zero.
    obstacles
        Obstacle centres at each sample [m], shape (S+1, K, 2).
    """

    t: NDArray[np.float64]
    x: NDArray[np.float64]
    y: NDArray[np.float64]
    theta: NDArray[np.float64]
    v: NDArray[np.float64]
    omega: NDArray[np.float64]
    obstacles: NDArray[np.float64]

    @property
    def xy(self) -> NDArray[np.float64]:
        """Positions, shape (S+1, 2) [m]."""
        return np.stack([self.x, self.y], axis=-1)


@dataclass(frozen=True)
class RunResult:
    """One finished run: its record (what ended it, the metrics) and its samples.

    The record (:class:`iapf.sim.record.RunRecord`) holds every field of the run; the
    properties below read it, so a field lives in one place.

    Attributes
    ----------
    record
        The run's record; it has metrics (a result is a run that ended with a reason).
    trajectory
        The samples.
    scans
        Under ``sensing: lidar``, the scans and what perception showed (for drawing).
    """

    record: RunRecord
    trajectory: Trajectory
    scans: ScanLog | None = None

    def __post_init__(self) -> None:
        if self.record.metrics is None:
            r = self.record
            raise ValueError(f"{r.scenario}/{r.planner}/{r.plant}: the run failed")

    @property
    def scenario(self) -> str:
        """Name of the scenario."""
        return self.record.scenario

    @property
    def planner(self) -> str:
        """Name of the planner."""
        return self.record.planner

    @property
    def plant(self) -> str:
        """Name of the plant."""
        return self.record.plant

    @property
    def reason(self) -> Reason:
        """What ended the run."""
        return Reason(self.record.reason)

    @property
    def message(self) -> str:
        """What ended the run, in words."""
        return self.record.message

    @property
    def metrics(self) -> Metrics:
        """The run's metrics."""
        return cast(Metrics, self.record.metrics)  # never None: see __post_init__

    @property
    def wall_time_s(self) -> float:
        """Wall-clock time of the run [s]."""
        return self.record.wall_time_s

    @property
    def extras(self) -> dict[str, float]:
        """The record's numeric extras (e.g. physics peaks), by name."""
        return {k: float(v) for k, v in self.record.extras if isinstance(v, int | float)}

    @property
    def success(self) -> bool:
        """True when the goal was reached."""
        return self.reason is Reason.REACHED


def simulate(scenario: Scenario, planner: Planner | str, plant: Plant) -> RunResult:
    """Run ``planner`` on ``plant`` in ``scenario`` until a termination reason.

    ``planner`` is a planner of :mod:`iapf.core.planning`, or a registered name
    (:mod:`iapf.sim.registry`) built for ``scenario``. Each control step the loop
    samples the state, checks for termination (fault, collision, reached, stuck,
    timeout, in that order: :mod:`iapf.sim.termination`), shows the planner the
    obstacles at this instant (:meth:`iapf.world.motion.ObstacleMotion.view`) and gets
    the command: from the force through the polar law (Eq. 11-14) for
    ``output == "force"``, or from the planner itself, saturated to the controller's
    limits, for ``"command"``; then it steps the plant by one control period. It never
    runs past ``simulation.time_limit``, and never takes more control steps than that
    limit holds (counted, so a plant whose clock stalls still ends). A non-finite command
    from a command planner, a planner or plant that raises (or calls ``sys.exit``), or a
    non-finite time ends the run with reason ``fault``, the exception in its message.

    The outcome (reached, stuck) is judged on the true pose; the robot acts on the pose
    its sensing reports, and when the two differ at the end the message gives the
    sensed distance to the goal beside the true one.
    """
    # Under sensing: lidar the planner sees what the laser shows (iapf.sim.laser_sight).
    sight = LaserSight(scenario, planner) if scenario.sensing == "lidar" else None
    if sight is not None:
        planner = sight.planner
    elif isinstance(planner, str):
        planner = make_planner(planner, scenario)
    started = time.perf_counter()
    dt = scenario.simulation.dt
    goal = (scenario.goal.x, scenario.goal.y)
    ctrl = scenario.controller
    limits = Limits.of(scenario)
    watch = StuckWatch(limits, SCALAR)
    motion = scenario.motion
    view_at = motion.view
    # The dispatch on the planner's output is decided once, not every step.
    force, command = _methods(planner)
    try:
        state = plant.reset(scenario)
    except (Exception, SystemExit) as exc:  # a plug-in's fault, reported in one line
        raise PlantFaultError(f"plant {plant.name!r}: reset failed: {_one_line(exc)}") from None
    max_steps = math.ceil(limits.time_limit / dt) + 1
    if sight is not None:
        sight.attach(scanning(plant))
        view_at = sight.view
    v, omega = 0.0, 0.0
    planner_fault: str | None = None
    rows: list[tuple[float, float, float, float, float, float]] = []
    while True:
        # The robot acts on the pose its sensing reports (the true one by default);
        # the outcome is judged on the true pose.
        x, y, theta = state.sensed or (state.x, state.y, state.theta)
        rho = math.hypot(goal[0] - state.x, goal[1] - state.y)
        finite = finite_pose(state.x, state.y, state.theta) and math.isfinite(state.t)
        if len(rows) >= max_steps and planner_fault is None:
            planner_fault = (
                f"plant {plant.name!r}: {len(rows)} control steps and its clock at "
                f"t = {state.t:g} s; its time does not advance"
            )
        faulted = state.fault is not None or planner_fault is not None
        code = reason_code(faulted, finite, state.contact, rho, state.t, limits, watch, SCALAR)
        if code != RUNNING:
            break
        view = view_at(state.t)
        if sight is not None and sight.planner is not planner:  # rebuilt from a grown map
            planner = sight.planner
            force, command = _methods(planner)
        try:
            if force is not None:
                fx, fy = force(x, y, goal, view)
                v, omega = polar_law(x, y, theta, fx, fy, goal, ctrl)
            else:
                assert command is not None
                pose = Pose(x, y, theta, v, omega, state.t)
                v, omega = _saturated(command(pose, goal, view), ctrl)
        except (Exception, SystemExit) as exc:  # a plug-in's fault ends the run, recorded
            planner_fault = f"planner {planner.name!r} raised {_one_line(exc)}"
            continue  # the check above ends the run at this sample
        if command is not None and not (math.isfinite(v) and math.isfinite(omega)):
            planner_fault = f"planner {planner.name!r} returned a non-finite command"
            continue
        rows.append((state.t, state.x, state.y, state.theta, v, omega))
        last = Command(v, omega)
        try:
            state = plant.step(last, dt)
        except (Exception, SystemExit) as exc:
            planner_fault = f"plant {plant.name!r} raised {_one_line(exc)}"
    rows.append((state.t, state.x, state.y, state.theta, 0.0, 0.0))
    reason, message = describe(code, state.t, state.fault or planner_fault, limits)
    if state.sensed is not None and state.sensed[:2] != (state.x, state.y):
        sensed_rho = math.hypot(goal[0] - state.sensed[0], goal[1] - state.sensed[1])
        message += f"; true pose {rho:.3g} m from the goal, sensed {sensed_rho:.3g} m"
    traj = _trajectory(rows, motion)
    metrics = compute_metrics(traj, scenario, reached=reason is Reason.REACHED)
    wall = time.perf_counter() - started
    extras = _plant_extras(plant) | ({} if sight is None else sight.extras())
    record = RunRecord(
        scenario.name,
        planner.name,
        plant.name,
        reason.value,
        message,
        metrics,
        wall,
        sensing=scenario.sensing,
        extras=tuple(sorted(extras.items())),
    )
    return RunResult(record, traj, None if sight is None else sight.log())


class PlantFaultError(IapfError):
    """A plant that cannot even start a run (its ``reset`` raised), in one line."""


def _one_line(exc: BaseException) -> str:
    """``Type: message`` of ``exc`` on one line, at most 300 characters."""
    text = " ".join(f"{type(exc).__name__}: {exc}".split())
    return text if len(text) <= 300 else text[:297] + "..."


def _methods(
    planner: Planner,
) -> tuple[Callable[..., tuple[float, float]] | None, Callable[..., tuple[float, float]] | None]:
    """``(force, None)`` for a force planner, ``(None, command)`` for a command planner."""
    if planner.output == "force":
        return cast(ForcePlanner, planner).force, None
    return None, cast(CommandPlanner, planner).command


def _plant_extras(plant: Plant) -> dict[str, float]:
    """The plant's per-run figures (reversals, slip, ...) when it reports any."""
    return dict(plant.extras()) if isinstance(plant, ReportingPlant) else {}


def _saturated(command: tuple[float, float], ctrl: ControllerParams) -> tuple[float, float]:
    """A command planner's ``(v, ω)`` clipped to the controller's limits (NaN stays NaN)."""
    v, omega = float(command[0]), float(command[1])
    if math.isfinite(v):
        v = max(-ctrl.v_max, min(ctrl.v_max, v))
    if math.isfinite(omega):
        omega = max(-ctrl.omega_max, min(ctrl.omega_max, omega))
    return v, omega


def _trajectory(
    rows: list[tuple[float, float, float, float, float, float]], motion: ObstacleMotion
) -> Trajectory:
    data = np.asarray(rows, dtype=float)
    t = data[:, 0]
    obstacles = motion.positions(t)
    return Trajectory(t, data[:, 1], data[:, 2], data[:, 3], data[:, 4], data[:, 5], obstacles)
