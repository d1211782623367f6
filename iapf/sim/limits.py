"""Command limits shared by every plant: what a real robot could follow.

Each control step the requested ``(v, ω)`` is limited in this order, all limits from
the robot spec (:class:`iapf.world.robot.RobotSpec`):

1. saturation, ``|v| ≤ v_max`` and ``|ω| ≤ ω_max``;
2. the wheel-speed limit through the one wheel mapper (:mod:`iapf.sim.wheels`): both
   wheels scaled alike, which keeps the curvature ω/v;
3. the acceleration limits ``|dv/dt| ≤ a_max`` and ``|dω/dt| ≤ α_max``: the step from
   the last applied command toward the target is shortened by one factor, so the
   applied command moves along the straight line between the two. Both ends satisfy
   the limits of 1 and 2, and the set they allow is convex, so every point between
   does too.

The kinematic plant integrates the limited command exactly; the physics plants hand
it to their wheel drivers. The comparison of plants is then like for like.
"""

from __future__ import annotations

from typing import Any

from iapf.core.control import Command
from iapf.core.numerics import SCALAR, Ops
from iapf.sim.wheels import WheelMapper
from iapf.world.robot import RobotSpec

#: Speeds within this of zero count as neither direction when counting reversals [m/s].
REVERSAL_DEADBAND = 1e-3


class CommandLimits:
    """The robot spec's command limits, applied to floats or to arrays of robots alike.

    This is the one implementation of steps 1-3 above: :class:`CommandLimiter` calls it
    with :data:`~iapf.core.numerics.SCALAR` for one robot, the batched loop
    (:mod:`iapf.sim.batched`) with :data:`~iapf.core.numerics.ARRAY`, so both give the
    same floats for the same state.

    Parameters
    ----------
    spec
        Supplies ``v_max`` [m/s], ``omega_max`` [rad/s], ``a_max`` [m/s²],
        ``alpha_max`` [rad/s²] and, through the mapper, the wheels' limit.
    """

    __slots__ = ("a_max", "alpha_max", "mapper", "omega_max", "v_max")

    def __init__(self, spec: RobotSpec) -> None:
        # Plain floats: called once per control step.
        self.v_max = float(spec.v_max)
        self.omega_max = float(spec.omega_max)
        self.a_max = float(spec.a_max)
        self.alpha_max = float(spec.alpha_max)
        self.mapper = WheelMapper(spec)

    def target(self, v: Any, omega: Any, ops: Ops = SCALAR) -> tuple[Any, Any]:
        """``(v, omega)`` [m/s], [rad/s] saturated and wheel-limited (steps 1 and 2)."""
        v = ops.clip(v, -self.v_max, self.v_max)
        omega = ops.clip(omega, -self.omega_max, self.omega_max)
        _, _, scale = self.mapper.speeds(v, omega, ops)
        over = scale < 1.0
        return ops.where(over, v * scale, v), ops.where(over, omega * scale, omega)

    def apply(
        self, v: Any, omega: Any, last_v: Any, last_omega: Any, dt: float, ops: Ops = SCALAR
    ) -> tuple[Any, Any]:
        """The command to apply for the next ``dt`` [s] after ``(last_v, last_omega)``.

        Steps 1 and 2 give the target; step 3 shortens the step from the last command
        toward it by one factor, so the applied command lies on the segment between.
        """
        v, omega = self.target(v, omega, ops)
        dv, dw = v - last_v, omega - last_omega
        reach_v, reach_w = self.a_max * dt, self.alpha_max * dt
        abs_dv, abs_dw = ops.abs(dv), ops.abs(dw)
        scale = ops.where(abs_dv > reach_v, reach_v / ops.where(abs_dv > 0.0, abs_dv, 1.0), 1.0)
        turn = abs_dw * scale > reach_w
        scale = ops.where(turn, reach_w / ops.where(abs_dw > 0.0, abs_dw, 1.0), scale)
        full = scale == 1.0
        return (
            ops.where(full, v, last_v + scale * dv),
            ops.where(full, omega, last_omega + scale * dw),
        )


class CommandLimiter:
    """Limits successive commands for one robot; :meth:`reset` at the start of a run.

    It remembers the last applied command (the rate limits' memory) and counts the
    run's speed reversals (sign changes of the applied v) in :attr:`reversals`; the
    limits themselves are :class:`CommandLimits`.

    Parameters
    ----------
    spec
        The robot whose limits apply.
    """

    __slots__ = ("direction", "last", "limits", "reversals")

    def __init__(self, spec: RobotSpec) -> None:
        self.limits = CommandLimits(spec)
        self.last = Command(0.0, 0.0)
        self.direction = 0.0
        self.reversals = 0

    def reset(self, command: Command | None = None) -> None:
        """Start from ``command`` (the robot at rest by default); zero the reversal count."""
        self.last = Command(0.0, 0.0) if command is None else command
        self.direction = 0.0
        self.reversals = 0

    def target(self, command: Command) -> Command:
        """``command`` saturated and wheel-limited (steps 1 and 2), without rate limits."""
        return Command(*self.limits.target(command.v, command.omega))

    def __call__(self, command: Command, dt: float) -> Command:
        """The command to apply for the next ``dt`` [s]; remembered as the last one.

        A non-finite request passes through unchanged, so the plant can report it.
        """
        if not (abs(command.v) < float("inf") and abs(command.omega) < float("inf")):
            return command
        last = self.last
        applied = Command(*self.limits.apply(command.v, command.omega, last.v, last.omega, dt))
        self.last = applied
        self._count_reversal(applied.v)
        return applied

    def _count_reversal(self, v: float) -> None:
        """Count sign changes of v, ignoring speeds inside :data:`REVERSAL_DEADBAND`."""
        if abs(v) <= REVERSAL_DEADBAND:
            return
        sign = 1.0 if v > 0.0 else -1.0
        if self.direction != 0.0 and sign != self.direction:
            self.reversals += 1
        self.direction = sign
