"""The wheel-speed mapper: unicycle (v, ω) to and from wheel speeds (pure math).

For a differential drive with wheel radius ``r`` and track ``b`` (distance between
the wheels' contact points; a skid base's effective track, ``track_multiplier × track``,
as its maker's controller uses, since its scrubbing wheels turn it slower than the
geometric track predicts), the unicycle of Eq. 10 maps to wheel angular speeds

    ω_L = (v − ω b / 2) / r,        ω_R = (v + ω b / 2) / r,

and back ``v = r (ω_R + ω_L) / 2``, ``ω = r (ω_R − ω_L) / b``. When either wheel
would exceed the speed limit both are scaled by the same factor, so the ratio
ω/v, i.e. the curvature of the path, is kept and only the speed along it drops.

This module imports no simulator: the kinematic and the physics plants share it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from iapf.core.numerics import SCALAR, Ops
from iapf.world.robot import RobotSpec


@dataclass(frozen=True, slots=True)
class WheelSpeeds:
    """Wheel angular speeds, positive driving forward.

    Attributes
    ----------
    left, right
        Angular speed of the left and right wheel [rad/s].
    scale
        Factor in (0, 1] applied to reach the speed limit (1 when none was needed).
    """

    left: float
    right: float
    scale: float = 1.0


class WheelMapper:
    """(v, ω) ↔ (ω_L, ω_R) for one robot spec.

    Parameters
    ----------
    spec
        Supplies ``wheel_radius`` [m], ``track`` [m], ``track_multiplier`` [1] and
        ``max_wheel_speed`` [rad/s].
    """

    __slots__ = ("half_track", "max_speed", "radius", "track")

    def __init__(self, spec: RobotSpec) -> None:
        # Plain floats: the closed loop calls this once per control step.
        self.radius = float(spec.wheel_radius)
        self.track = float(spec.effective_track)
        self.half_track = 0.5 * self.track
        self.max_speed = float(spec.max_wheel_speed)

    def speeds(self, v: Any, omega: Any, ops: Ops = SCALAR) -> tuple[Any, Any, Any]:
        """Wheel speeds ``(left, right)`` [rad/s] for ``v`` [m/s], ``omega`` [rad/s], and the
        factor in (0, 1] that brings the faster wheel to ``max_wheel_speed`` (1 when it is
        within it); on floats (``ops=SCALAR``) or arrays (``ops=ARRAY``) alike.

        This is the one place the mapping and its limit are written: :meth:`to_wheels`
        and the command limits (:mod:`iapf.sim.limits`) both use it.
        """
        left = (v - omega * self.half_track) / self.radius
        right = (v + omega * self.half_track) / self.radius
        peak = ops.maximum(ops.abs(left), ops.abs(right))
        over = peak > self.max_speed
        scale = ops.where(over, self.max_speed / ops.where(over, peak, 1.0), 1.0)
        return left, right, scale

    def to_wheels(self, v: float, omega: float) -> WheelSpeeds:
        """Wheel speeds [rad/s] for linear speed ``v`` [m/s] and turn rate ``omega`` [rad/s].

        Saturates at ``max_wheel_speed`` by scaling both wheels alike, keeping the
        curvature ω/v. Non-finite input gives non-finite output (the plant reports it).
        """
        left, right, scale = self.speeds(v, omega)
        if scale < 1.0:
            return WheelSpeeds(left * scale, right * scale, scale)
        return WheelSpeeds(left, right)

    def to_body(self, left: float, right: float) -> tuple[float, float]:
        """``(v, ω)`` [m/s], [rad/s] from wheel speeds ``left``, ``right`` [rad/s]."""
        return self.radius * 0.5 * (right + left), self.radius * (right - left) / self.track


def skid_slip(radius: float, left: float, right: float, forward: float) -> float:
    """A skid base's traction slip [m/s]: mean rim speed of the two sides against the
    base's forward speed.

    Turning, a skid base's wheels slip by design (they scrub: the base turns less than
    ``r (ω_R − ω_L) / track``), in opposite senses on the two sides; that part cancels
    in the mean. What is left grows when the wheels spin without moving the base
    along, which is what the slip fault is for.
    """
    return abs(radius * 0.5 * (left + right) - forward)


def turn_radius(v: float, omega: float) -> float:
    """Radius of the arc driven at (v, ω) [m]; inf for a straight line, 0 for a spin."""
    if omega == 0.0:
        return math.inf
    return abs(v / omega)
