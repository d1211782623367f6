"""Bounds that keep every run finite and every collision seen.

Two checks of a whole scenario, run by its validator:

- :func:`check_run_length`: a time limit of at least one control period, at most
  :data:`~iapf.world.settings.MAX_CONTROL_STEPS` control steps
  (``time_limit / dt``) and :data:`~iapf.world.settings.MAX_PHYSICS_SUBSTEPS`
  physics substeps (``time_limit / physics_dt``) per run;
- :func:`check_obstacle_speeds`: no obstacle fast enough to pass through the robot
  between two control steps, where collisions are tested (the robot's top speed
  counts: the smaller of the controller's ``v_max`` and the wheels' limit).

Both raise :class:`~iapf.core.errors.FieldValueError` naming the field to change.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Protocol

from iapf.core.errors import FieldValueError
from iapf.world.settings import (
    MAX_CONTROL_STEPS,
    MAX_PHYSICS_SUBSTEPS,
    PhysicsParams,
    SimulationParams,
)


class MovingDisc(Protocol):
    """What :func:`check_obstacle_speeds` reads of an obstacle."""

    @property
    def radius(self) -> float:
        """Radius [m]."""
        ...

    @property
    def velocity(self) -> tuple[float, float]:
        """Constant velocity [m/s]."""
        ...


def check_run_length(sim: SimulationParams, physics: PhysicsParams) -> None:
    """Refuse timing that makes a run too short to step or too long to finish.

    Parameters
    ----------
    sim
        Control period ``dt`` [s] and ``time_limit`` [s].
    physics
        Physics step ``physics_dt`` [s] (the bullet plant's substep).

    Raises
    ------
    FieldValueError
        Naming ``simulation.time_limit``, ``simulation.dt`` or ``physics.physics_dt``.
    """
    if sim.time_limit < sim.dt:
        raise FieldValueError(
            "simulation.time_limit",
            f"{sim.time_limit:g} s is shorter than one control period (simulation.dt = "
            f"{sim.dt:g} s)",
        )
    steps = sim.time_limit / sim.dt
    if steps > MAX_CONTROL_STEPS:
        raise FieldValueError(
            "simulation.dt",
            f"{sim.dt:g} s makes {steps:.3g} control steps in simulation.time_limit = "
            f"{sim.time_limit:g} s; at most {MAX_CONTROL_STEPS} are allowed per run "
            "(raise dt or lower time_limit)",
        )
    substeps = sim.time_limit / physics.physics_dt
    if substeps > MAX_PHYSICS_SUBSTEPS:
        raise FieldValueError(
            "physics.physics_dt",
            f"{physics.physics_dt:g} s makes {substeps:.3g} physics substeps in "
            f"simulation.time_limit = {sim.time_limit:g} s; at most {MAX_PHYSICS_SUBSTEPS} "
            "are allowed per run (raise physics_dt or lower time_limit)",
        )


def check_obstacle_speeds(
    obstacles: Sequence[MovingDisc], footprint_radius: float, robot_speed: float, dt: float
) -> None:
    """Refuse an obstacle that could pass through the robot between two control steps.

    Contact is tested once per control period, so in one period the obstacle and
    the robot together must close less than the sum of their radii:
    ``(|v_obs| + v_robot) dt < r_obs + r_footprint``.

    Parameters
    ----------
    obstacles
        Each with ``radius`` [m] and ``velocity`` [m/s].
    footprint_radius
        The robot's footprint radius [m].
    robot_speed
        The robot's top speed [m/s] in this scenario: the least of the controller's
        ``v_max``, the spec's and the wheels' (``RobotSpec.motion``).
    dt
        Control period [s].

    Raises
    ------
    FieldValueError
        Naming ``obstacles[k].velocity`` (``simulation.dt`` for a static obstacle
        that the robot alone could step over).
    """
    for k, obs in enumerate(obstacles):
        speed = math.hypot(*obs.velocity)
        closing = (speed + robot_speed) * dt
        reach = obs.radius + footprint_radius
        if closing < reach:
            continue
        where = f"the robot and obstacles[{k}] close {closing:.3g} m in one step of {dt:g} s"
        why = f"not less than the sum of their radii ({reach:.3g} m), so they could pass"
        if speed == 0:
            raise FieldValueError(
                "simulation.dt",
                f"too long: at its top speed ({robot_speed:.3g} m/s, the least of controller.v_max "
                f"and the robot's limits) {where}, {why} through "
                "each other between steps",
            )
        raise FieldValueError(
            f"obstacles[{k}].velocity",
            f"speed {speed:.3g} m/s is too fast: with the robot's top speed "
            f"({robot_speed:.3g} m/s, the least of controller.v_max and the robot's limits) "
            f"{where}, {why} through each other between steps",
        )
