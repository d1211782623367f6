"""Physics timing shared by every engine (pure: imports no simulator).

:func:`substeps` checks that the control period is a whole number of physics steps;
:class:`PhysicsLoopBench` is one ``physics_loop_vs_raw_step`` measurement, whichever
engine made it.
"""

from __future__ import annotations

from dataclasses import dataclass

from iapf.core.errors import IapfError


class PhysicsRateError(IapfError, ValueError):
    """The control period is not an integer multiple of the physics step."""


def substeps(dt: float, physics_dt: float) -> int:
    """Physics steps per control period.

    Parameters
    ----------
    dt
        Control period, ``simulation.dt`` [s].
    physics_dt
        Physics step, ``physics.physics_dt`` [s].

    Raises
    ------
    PhysicsRateError
        If ``dt`` is not a whole multiple of ``physics_dt`` (both are named).
    """
    ratio = dt / physics_dt
    count = round(ratio)
    if count < 1 or abs(ratio - count) > 1e-9 * max(1.0, ratio):
        raise PhysicsRateError(
            f"simulation.dt = {dt:g} s must be an integer multiple of "
            f"physics.physics_dt = {physics_dt:g} s (ratio {ratio:.6g})"
        )
    return count


@dataclass(frozen=True, slots=True)
class PhysicsLoopBench:
    """One measurement of the closed loop against bare stepping.

    Rates are physics steps per second of this process's CPU time, so other jobs on
    a shared machine do not skew them; the wall-clock ratio is kept beside them.

    Attributes
    ----------
    loop_steps_per_s
        Physics steps per CPU second of the closed-loop run [1/s].
    raw_steps_per_s
        Bare ``stepSimulation`` calls per CPU second in the same world [1/s].
    ratio
        ``loop_steps_per_s / raw_steps_per_s``: the bench key
        ``physics_loop_vs_raw_step``.
    ratio_actuated
        The same ratio with the raw side also paying for setting the wheel torques
        before each step (a torque-driven robot cannot be stepped without it).
    ratio_wall
        The same ratio from wall-clock time (sensitive to machine load).
    physics_steps, control_steps
        Steps of the closed-loop run.
    loop_wall_s
        Wall time of the fastest closed-loop run, world building included [s].
    reason
        How the run ended.
    """

    loop_steps_per_s: float
    raw_steps_per_s: float
    ratio: float
    ratio_actuated: float
    ratio_wall: float
    physics_steps: int
    control_steps: int
    loop_wall_s: float
    reason: str
