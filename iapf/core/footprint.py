"""The robot's footprint seen from above, a circle or an oriented box, against discs.

One function measures the gap between the footprint and round obstacles, vectorised
over the obstacles (and over poses): :func:`box_disc_gap`, the signed distance from
an oriented box to each disc. Every user of a box footprint calls it (the kinematic
plant's contact, the run metrics, scenario validation, the planners that take the
robot's size), so they cannot disagree about when the robot touches.

For a box of half extents ``(a, b)`` centred at ``(x, y)`` with heading ``θ``, a disc
of radius ``r`` centred at ``c`` is first put in the box frame,
``p = R(−θ) (c − (x, y))``; with ``q = |p| − (a, b)`` the signed distance from the box
to the point is ``‖max(q, 0)‖ + min(max(q_x, q_y), 0)`` (negative inside), and the
gap to the disc is that minus ``r``: positive apart, zero touching, negative
overlapping. Where positive it is the exact Euclidean distance between the two sets.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray


def box_disc_gap(
    x: ArrayLike,
    y: ArrayLike,
    theta: ArrayLike,
    half_length: float,
    half_width: float,
    centres: ArrayLike,
    radii: ArrayLike,
) -> NDArray[np.float64]:
    """Signed gap [m] between an oriented box and each of K discs.

    Parameters
    ----------
    x, y, theta
        Box centre [m] and heading [rad]: scalars, or arrays of one shape ``S``.
    half_length, half_width
        Half extents of the box along its heading and across it [m].
    centres
        Disc centres [m], shape (K, 2), or ``S + (K, 2)`` for discs that move with
        the poses (a trajectory's obstacles, sample by sample).
    radii
        Disc radii [m], shape (K,).

    Returns
    -------
    Array of shape ``S + (K,)``: > 0 apart, 0 touching, < 0 overlapping.
    """
    c = np.asarray(centres, dtype=float)
    px = np.asarray(x, dtype=float)[..., None]
    py = np.asarray(y, dtype=float)[..., None]
    th = np.asarray(theta, dtype=float)[..., None]
    cos_t, sin_t = np.cos(th), np.sin(th)
    dx, dy = c[..., 0] - px, c[..., 1] - py
    qx = np.abs(cos_t * dx + sin_t * dy) - half_length
    qy = np.abs(-sin_t * dx + cos_t * dy) - half_width
    outside = np.hypot(np.maximum(qx, 0.0), np.maximum(qy, 0.0))
    inside = np.minimum(np.maximum(qx, qy), 0.0)
    gap: NDArray[np.float64] = outside + inside - np.asarray(radii, dtype=float)
    return gap


@dataclass(frozen=True, slots=True)
class Footprint:
    """The robot's outline seen from above: a circle, or a box with its bounding circle.

    Attributes
    ----------
    radius
        Radius of the bounding circle [m] (the footprint itself when not a box).
    half_length, half_width
        Half extents of the box [m]; both 0 for a circular footprint.
    """

    radius: float
    half_length: float = 0.0
    half_width: float = 0.0

    @property
    def is_box(self) -> bool:
        """Whether the outline is a box."""
        return self.half_length > 0.0

    @property
    def inscribed(self) -> float:
        """Radius of the largest circle inside the outline [m]."""
        return min(self.half_length, self.half_width) if self.is_box else self.radius

    def gaps(self, x: Any, y: Any, theta: Any, centres: ArrayLike, radii: ArrayLike) -> Any:
        """Signed gap [m] to each disc from the outline at pose(s) ``(x, y, theta)``.

        Same shapes as :func:`box_disc_gap`; a circle ignores ``theta``.
        """
        if self.is_box:
            return box_disc_gap(x, y, theta, self.half_length, self.half_width, centres, radii)
        c = np.asarray(centres, dtype=float)
        dist = np.hypot(
            c[..., 0] - np.asarray(x, dtype=float)[..., None],
            c[..., 1] - np.asarray(y, dtype=float)[..., None],
        )
        return dist - np.asarray(radii, dtype=float) - self.radius

    def touches(self, x: float, y: float, theta: float, centres: Any, radii: Any) -> bool:
        """Whether the outline at one pose overlaps any disc (gap below 0)."""
        if len(radii) == 0:
            return False
        return bool(np.min(self.gaps(x, y, theta, centres, radii)) < 0.0)
