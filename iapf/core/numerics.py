"""Elementwise numerics shared by the scalar hot loop and the vectorized paths.

The field, controller and unicycle formulas are written once against a tiny
"ops" namespace. :data:`SCALAR` evaluates them on Python floats with :mod:`math`
(a single robot's closed loop, where NumPy's per-call overhead would dominate);
:data:`ARRAY` evaluates the same expressions on broadcast NumPy arrays (field maps,
batched Monte Carlo). Tests check that both give the same numbers.
"""

from __future__ import annotations

import math
from typing import Any, Final

import numpy as np

#: Largest exponent passed to ``exp``; ``exp(50)`` is ~5e21, far past any gate's
#: saturation, and keeps ``math.exp`` from raising OverflowError.
EXP_CLAMP: Final = 50.0
#: Distances below this are treated as zero when forming unit vectors [m].
DISTANCE_EPS: Final = 1e-9


def _scalar_sinc(h: float) -> float:
    if abs(h) < 1e-6:
        return 1.0 - h * h / 6.0
    return math.sin(h) / h


class ScalarOps:
    """Operations on Python floats (fast for one robot)."""

    abs = staticmethod(abs)
    exp = staticmethod(math.exp)
    sqrt = staticmethod(math.sqrt)
    sin = staticmethod(math.sin)
    cos = staticmethod(math.cos)
    atan2 = staticmethod(math.atan2)
    sinc = staticmethod(_scalar_sinc)

    @staticmethod
    def clip(a: float, lo: float, hi: float) -> float:
        return lo if a < lo else hi if a > hi else a

    @staticmethod
    def maximum(a: float, b: float) -> float:
        return a if a > b else b

    @staticmethod
    def minimum(a: float, b: float) -> float:
        return a if a < b else b

    @staticmethod
    def where(cond: bool, a: float, b: float) -> float:
        return a if cond else b


class ArrayOps:
    """The same operations on broadcast NumPy arrays, giving the same floats elementwise."""

    abs = staticmethod(np.abs)
    exp = staticmethod(np.exp)
    sqrt = staticmethod(np.sqrt)
    sin = staticmethod(np.sin)
    cos = staticmethod(np.cos)
    atan2 = staticmethod(np.arctan2)
    clip = staticmethod(np.clip)
    maximum = staticmethod(np.maximum)
    minimum = staticmethod(np.minimum)
    where = staticmethod(np.where)

    @staticmethod
    def sinc(h: Any) -> Any:
        # The scalar's arithmetic, not np.sinc (sin(pi x)/(pi x) rounds differently).
        h = np.asarray(h, dtype=float)
        small = np.abs(h) < 1e-6
        return np.where(small, 1.0 - h * h / 6.0, np.sin(h) / np.where(small, 1.0, h))


#: An ops namespace: :class:`ScalarOps` or :class:`ArrayOps`. Duck-typed on purpose:
#: the same expression returns a float for one and an array for the other.
Ops = Any
SCALAR: Final = ScalarOps
ARRAY: Final = ArrayOps


_TAU: Final = 2.0 * math.pi


def wrap_angle(angle: Any) -> Any:
    """Wrap an angle to ``[-pi, pi)`` [rad]; floats and arrays alike.

    This is the project's one angle-wrap helper. On arrays it uses ``np.mod``, which
    computes Python's float ``%`` (``fmod`` with the sign fixed), so an angle wraps to
    the same float in the single-robot loop and in the batched one.
    """
    if isinstance(angle, float | int):
        wrapped = (angle + math.pi) % _TAU - math.pi
        # Just below -pi, the sum rounds so that % gives tau - pi = +pi: fold it back.
        return -math.pi if wrapped >= math.pi else wrapped
    wrapped = np.mod(angle + math.pi, _TAU) - math.pi
    return np.where(wrapped >= math.pi, -math.pi, wrapped)
