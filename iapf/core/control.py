"""The polar controller that turns the field's force into (v, ω) (paper Eq. 11-14).

Two speed laws share the paper's heading law ``ω = k_α α``:

``"paper"``
    Eq. 13 as printed, ``v = k_ρ ρ cos α`` saturated at ``v_max``. Far from the goal
    ``k_ρ ρ`` is many times ``v_max``, so v is ``±v_max`` by the sign of ``cos α``: the
    robot reverses at full speed each time the force swings past its side, and near
    obstacles that happens many times a run. No robot can follow such a command.
``"smooth"`` (default)
    ``v = v_max tanh(k_ρ ρ / v_max) max(cos α, 0)``: turn in place toward a force
    behind the robot, then drive forward. v is continuous in ρ and α (zero at
    ``|α| = π/2`` from both sides), never negative, so never reverses, and within
    ``v_max / k_ρ`` of the goal it is the paper's ``k_ρ ρ cos α``. Turning first was
    chosen over hysteresis around ``|α| = π/2`` because it needs no memory, so the
    law stays a pure function of the pose and the force, and the scalar and array
    evaluations stay identical.
"""

from __future__ import annotations

from typing import Any, Literal, NamedTuple

from pydantic.dataclasses import dataclass as pdataclass

from iapf.core.numerics import SCALAR, Ops, wrap_angle
from iapf.core.params import STRICT, param

#: tanh(x) is 1 to double precision past this; clipping keeps exp from overflowing.
_TANH_FLAT = 20.0


@pdataclass(frozen=True, config=STRICT)
class ControllerParams:
    """Gains and limits of the polar controller (Eq. 13-14)."""

    k_rho: float = param(0.5, "1/s", "Linear gain k_ρ of v = k_ρ ρ cos α", gt=0)
    k_alpha: float = param(1.0, "1/s", "Angular gain k_α of ω = k_α α", gt=0)
    v_max: float = param(
        0.5,
        "m/s",
        "The controller's speed cap |v| <= v_max; the robot spec's limits apply too",
        gt=0,
    )
    omega_max: float = param(
        2.0,
        "rad/s",
        "The controller's turn-rate cap |ω| <= ω_max; the spec's limit applies too",
        gt=0,
    )
    goal_tolerance: float = param(0.1, "m", "The goal counts as reached within this distance", gt=0)
    law: Literal["smooth", "paper"] = param(
        "smooth", "1", "Speed law: 'smooth' (turn first, never reverse) or 'paper' (Eq. 13)"
    )


class Command(NamedTuple):
    """A velocity command for the unicycle (an immutable record, made every step).

    Attributes
    ----------
    v
        Linear velocity along the heading [m/s].
    omega
        Turn rate, counter-clockwise positive [rad/s].
    """

    v: float
    omega: float


def _tanh(x: Any, ops: Ops) -> Any:
    """tanh for x ≥ 0 from the ops' exp (x clipped so exp cannot overflow)."""
    e = ops.exp(2.0 * ops.minimum(x, _TANH_FLAT))
    return 1.0 - 2.0 / (e + 1.0)


def polar_law(
    x: Any,
    y: Any,
    theta: Any,
    fx: Any,
    fy: Any,
    goal: tuple[Any, Any],
    params: ControllerParams,
    ops: Ops = SCALAR,
) -> tuple[Any, Any]:
    """(v, ω) from the robot's pose and the field's force (Eq. 11, 13, 14).

    ``ρ`` is the distance to the goal [m]; ``α = wrap(atan2(F_y, F_x) - θ)`` [rad]
    (Eq. 11 with atan2, so the force's quadrant is kept). The speed follows
    ``params.law`` (see the module doc); ``ω = k_α α`` (Eq. 14). Both outputs are
    saturated. Inside the goal tolerance the command is zero. Works on floats
    (``ops=SCALAR``) or arrays (``ops=ARRAY``).

    Returns
    -------
    v, omega
        [m/s], [rad/s].
    """
    dx = goal[0] - x
    dy = goal[1] - y
    rho = ops.sqrt(dx * dx + dy * dy)
    alpha = wrap_angle(ops.atan2(fy, fx) - theta)
    if params.law == "paper":
        v = ops.clip(params.k_rho * rho * ops.cos(alpha), -params.v_max, params.v_max)
    else:
        reach = _tanh(params.k_rho * rho / params.v_max, ops)
        v = params.v_max * reach * ops.maximum(ops.cos(alpha), 0.0)
    omega = ops.clip(params.k_alpha * alpha, -params.omega_max, params.omega_max)
    moving = ops.where(rho > params.goal_tolerance, 1.0, 0.0)
    return v * moving, omega * moving
