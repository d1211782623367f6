"""Pose arithmetic on PyBullet's (x, y, z, w) quaternions (pure math, no simulator).

Written with :mod:`math` on floats: the plant calls these once per control step,
where NumPy's per-call overhead would cost more than the arithmetic.
"""

from __future__ import annotations

import math
from collections.abc import Sequence


def yaw_of(q: Sequence[float]) -> float:
    """Heading θ [rad] in [-π, π] of quaternion ``q = (x, y, z, w)``.

    The angle of the body x-axis projected on the ground, so it stays defined while
    the robot pitches or rolls.
    """
    x, y, z, w = q
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def tilt_of(q: Sequence[float]) -> float:
    """Angle between the body z-axis and the world z-axis [rad], in [0, π].

    Combines roll and pitch: ``cos(tilt) = R_zz = 1 − 2 (x² + y²)``.
    """
    x, y, _, _ = q
    return math.acos(max(-1.0, min(1.0, 1.0 - 2.0 * (x * x + y * y))))
