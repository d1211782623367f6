"""A spatial index of the obstacles for the many-obstacle force kernels.

With K obstacles IAPF's pair test (Eq. 6) looks at K(K-1)/2 pairs, and every
obstacle's switch is evaluated at every query point although all but a few are
exactly zero there. :class:`ObstacleIndex` holds the obstacles as arrays, the pairs
within reach (found with a KD-tree, :class:`scipy.spatial.cKDTree`) and KD-trees over
the obstacles and the pairs' midpoints, so a query visits only what can act on it.

Building the index costs about as much as a few hundred scalar force evaluations,
so a planner keeps the last one in an :class:`IndexCache` and rebuilds it only when
the obstacles move; a static scene builds it once per run.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.spatial import cKDTree  # type: ignore[import-untyped]

FloatArray = NDArray[np.float64]

#: ``exp(-exp(z))`` is exactly 0.0 in double precision once ``z > ln(746)`` (the
#: smallest subnormal is ~4.9e-324 = exp(-744.4)); past ``ln(800)`` a Gompertz switch and
#: its derivative ``e^z exp(-e^z)`` are exactly zero, so dropping them changes no bit.
SWITCH_ZERO = math.log(800.0)


@dataclass(frozen=True)
class ObstacleIndex:
    """Obstacles and the virtual obstacles of their close pairs, indexed in space.

    Attributes
    ----------
    centres
        Obstacle centres, shape (K, 2) [m].
    edges
        Each obstacle's switch edge (the cone's radius R), shape (K,) [m].
    mids
        Midpoints of the pairs within reach, shape (P, 2) [m].
    reaches
        The virtual obstacles' radii ``virtual_reach·D/2 + r`` (Eq. 7), shape (P,) [m].
    """

    centres: FloatArray
    edges: FloatArray
    mids: FloatArray
    reaches: FloatArray
    tree: cKDTree
    mid_tree: cKDTree | None

    def near_obstacles(self, x: float, y: float, reach: float) -> list[int]:
        """Indices of obstacles whose centre is within ``max(edge) + reach`` of (x, y)."""
        return self.tree.query_ball_point((x, y), float(self.edges.max()) + reach)  # type: ignore[no-any-return]

    def near_pairs(self, x: float, y: float, reach: float) -> list[int]:
        """Indices of virtual obstacles whose centre is within ``max(reach) + reach``."""
        if self.mid_tree is None:
            return []
        return self.mid_tree.query_ball_point((x, y), float(self.reaches.max()) + reach)  # type: ignore[no-any-return]


def close_pairs(centres: FloatArray, limit: float) -> NDArray[np.intp]:
    """Pairs ``(i, j)``, i < j, with centre distance ``<= limit`` [m], shape (P, 2).

    The KD-tree's own distance test is widened by a part in 10⁹ and the result filtered
    with the same ``sqrt(dx² + dy²) <= limit`` as the pair loop, so both agree exactly.
    """
    if len(centres) < 2:
        return np.zeros((0, 2), dtype=np.intp)
    tree = cKDTree(centres)
    pairs = tree.query_pairs(limit * (1.0 + 1e-9), output_type="ndarray")
    pairs = np.sort(pairs, axis=1)
    d = centres[pairs[:, 0]] - centres[pairs[:, 1]]
    keep = np.sqrt(d[:, 0] * d[:, 0] + d[:, 1] * d[:, 1]) <= limit
    return np.asarray(pairs[keep], dtype=np.intp)


def within(
    points: FloatArray, centres: FloatArray, limit: float
) -> tuple[NDArray[np.intp], NDArray[np.intp]]:
    """Every (point i, centre j) with ``|points[i] - centres[j]| <= limit`` [m]: two
    index arrays of one length, from KD-trees over both sets (``limit`` widened by a
    part in 10⁹, so nothing at the limit is lost to the tree's round-off; a caller gets
    a few pairs just past it at most).

    Shapes: ``points`` (P, 2), ``centres`` (K, 2).
    """
    if not len(points) or not len(centres):
        empty = np.zeros(0, dtype=np.intp)
        return empty, empty
    found = cKDTree(points).sparse_distance_matrix(
        cKDTree(centres), limit * (1.0 + 1e-9), output_type="ndarray"
    )
    return np.asarray(found["i"], dtype=np.intp), np.asarray(found["j"], dtype=np.intp)


def build_index(
    obstacles: Sequence[tuple[float, float]],
    edges: Sequence[float] | float,
    pair_limit: float,
    virtual_reach: float,
    r: float,
) -> ObstacleIndex:
    """Index ``obstacles`` (K centres [m]) for the IAPF kernel (Eq. 4-7).

    ``pair_limit`` is the largest centre distance that makes a virtual obstacle [m];
    its radius is ``virtual_reach·D/2 + r`` [m].
    """
    centres = np.asarray(obstacles, dtype=float).reshape(-1, 2)
    edge = np.broadcast_to(np.asarray(edges, dtype=float), (len(centres),)).copy()
    pairs = close_pairs(centres, pair_limit)
    a, b = centres[pairs[:, 0]], centres[pairs[:, 1]]
    gap = np.sqrt((a[:, 0] - b[:, 0]) ** 2 + (a[:, 1] - b[:, 1]) ** 2)
    mids = np.stack([0.5 * (a[:, 0] + b[:, 0]), 0.5 * (a[:, 1] + b[:, 1])], axis=-1)
    reaches = 0.5 * gap * virtual_reach + r
    mid_tree = cKDTree(mids) if len(mids) else None
    return ObstacleIndex(centres, edge, mids, reaches, cKDTree(centres), mid_tree)


class IndexCache:
    """The last index built, reused while its inputs are equal: one per planner (a
    static scene builds its index once per run; moving obstacles rebuild it)."""

    __slots__ = ("_index", "_key")

    def __init__(self) -> None:
        self._key: object = None
        self._index: ObstacleIndex | None = None

    def get(
        self,
        obstacles: Sequence[tuple[float, float]],
        edges: Sequence[float] | float,
        pair_limit: float,
        virtual_reach: float,
        r: float,
    ) -> ObstacleIndex:
        """:func:`build_index` of these inputs, the cached one when they are unchanged."""
        edge_key = edges if isinstance(edges, float) else tuple(edges)
        key = (tuple(obstacles), edge_key, pair_limit, virtual_reach, r)
        if self._index is not None and self._key == key:
            return self._index
        self._index = build_index(obstacles, edges, pair_limit, virtual_reach, r)
        self._key = key
        return self._index
