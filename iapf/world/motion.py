"""The one obstacle-motion model: a cylinder moves at constant velocity.

Position at time ``t`` [s] is ``centre + velocity * t`` [m] (the paper's EN5/EN6).
Every user (the loop, the kinematic and physics plants, trajectories, figures, the
field maps) asks this module, so a future motion law changes in one place.

Two forms of the same arithmetic: :meth:`ObstacleMotion.positions` on NumPy arrays
(trajectories, figures), and :meth:`ObstacleMotion.position_tuples` /
:meth:`ObstacleMotion.view` on Python floats for the loop's per-step use, where a
NumPy call would cost more than the sum itself. Both compute ``c + v * t`` in the
same order, so they give bit-identical numbers.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from iapf.core.footprint import Footprint
from iapf.core.planning import ObstacleView

_Pairs = tuple[tuple[float, float], ...]
_new_tuple = tuple.__new__


@dataclass(frozen=True, eq=False)  # arrays: identity equality, never an ambiguous truth value
class ObstacleMotion:
    """K cylinders in constant-velocity motion.

    Attributes
    ----------
    centres
        Centres at t = 0 [m], shape (K, 2).
    velocities
        Velocities [m/s], shape (K, 2).
    radii
        Radii [m], shape (K,).
    """

    centres: NDArray[np.float64]
    velocities: NDArray[np.float64]
    radii: NDArray[np.float64]
    # Python-float copies for the per-step methods, made once.
    _rows: tuple[tuple[float, float, float, float], ...] = field(init=False, repr=False)
    _fixed: tuple[tuple[float, ...], _Pairs] = field(init=False, repr=False)
    _static_view: ObstacleView | None = field(init=False, repr=False)

    def __post_init__(self) -> None:
        c, v, r = self.centres, self.velocities, self.radii
        if not (c.ndim == 2 and c.shape[1:] == (2,) and c.shape == v.shape):
            raise ValueError(f"centres {c.shape} and velocities {v.shape} must both be (K, 2)")
        if r.shape != (c.shape[0],):
            raise ValueError(f"radii {r.shape} disagree with centres {c.shape}")
        rows = tuple(
            (cx, cy, vx, vy) for (cx, cy), (vx, vy) in zip(c.tolist(), v.tolist(), strict=True)
        )
        radii = tuple(float(x) for x in r.tolist())
        velocities = tuple((vx, vy) for _, _, vx, vy in rows)
        object.__setattr__(self, "_rows", rows)
        object.__setattr__(self, "_fixed", (radii, velocities))
        # A scene where nothing moves has one view for the whole run.
        static = None
        if not self.moving.any():
            static = ObstacleView(tuple((cx, cy) for cx, cy, _, _ in rows), radii, velocities)
        object.__setattr__(self, "_static_view", static)

    @classmethod
    def of(
        cls,
        centres: Sequence[Sequence[float]],
        velocities: Sequence[Sequence[float]],
        radii: Sequence[float],
    ) -> ObstacleMotion:
        """Build from per-obstacle sequences (K may be 0).

        Raises
        ------
        ValueError
            The three sequences do not describe the same K obstacles.
        """
        c = np.asarray(centres, dtype=float).reshape(-1, 2)
        v = np.asarray(velocities, dtype=float).reshape(-1, 2)
        r = np.asarray(radii, dtype=float).reshape(-1)
        return cls(c, v, r)

    @property
    def count(self) -> int:
        """Number of obstacles K."""
        return int(self.radii.shape[0])

    @property
    def moving(self) -> NDArray[np.bool_]:
        """Which obstacles move, shape (K,)."""
        moving: NDArray[np.bool_] = np.any(self.velocities != 0.0, axis=1)
        return moving

    def positions(self, t: ArrayLike) -> NDArray[np.float64]:
        """Centres at time(s) ``t`` [s]: shape (K, 2) for a scalar, (*t.shape, K, 2) else."""
        tt = np.asarray(t, dtype=float)
        return self.centres + tt[..., None, None] * self.velocities

    def position_tuples(self, t: float) -> _Pairs:
        """Centres at one time ``t`` [s] as float pairs [m] (the loop's per-step form)."""
        static = self._static_view
        if static is not None:
            return static.centres
        # A list comprehension, then tuple(): faster than tuple() of a generator.
        return tuple([(cx + vx * t, cy + vy * t) for cx, cy, vx, vy in self._rows])

    def overlaps(self, x: float, y: float, t: float, margin: float) -> bool:
        """Whether a disc of radius ``margin`` [m] at ``(x, y)`` [m] overlaps an obstacle at
        time ``t`` [s] (centre distance below ``radius + margin``): a plant's contact test."""
        hypot = math.hypot
        for (cx, cy, vx, vy), radius in zip(self._rows, self._fixed[0]):  # noqa: B905 (same K)
            if hypot(x - (cx + vx * t), y - (cy + vy * t)) < radius + margin:
                return True
        return False

    def touches(self, footprint: Footprint, x: float, y: float, theta: float, t: float) -> bool:
        """Whether the robot's outline at pose ``(x, y, theta)`` overlaps an obstacle at
        time ``t`` [s]: :meth:`overlaps` for a circle, the box gap for a box."""
        if not footprint.is_box:
            return self.overlaps(x, y, t, footprint.radius)
        return footprint.touches(x, y, theta, self.positions(t), self.radii)

    def view(self, t: float) -> ObstacleView:
        """What a planner sees at time ``t`` [s]: centres then, radii, velocities."""
        static = self._static_view
        if static is not None:
            return static
        radii, velocities = self._fixed
        centres = tuple([(cx + vx * t, cy + vy * t) for cx, cy, vx, vy in self._rows])
        # What ObstacleView._make does, without its Python-level call: one view a step.
        return _new_tuple(ObstacleView, (centres, radii, velocities))
