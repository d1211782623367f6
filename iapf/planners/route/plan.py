"""A route over the known map: a grid inflated by the footprint, the cheapest path on it,
shortcut against the same map, and the speed a robot can follow it at.

This is how ground navigation crosses dense clutter (BARN's cylinder fields, say): a
global planner over the map, then a local planner that follows the route
(:mod:`iapf.planners.route.follow`). The steps:

1. **Clearance field.** Every cell of a grid of ``resolution`` over the scene (start,
   goal and obstacles, padded by ``border``) gets its clearance: the distance from its
   centre to the nearest obstacle surface [m], computed exactly for discs.
2. **Inflation.** A cell is free when its clearance exceeds the robot's half-width
   plus ``margin``. The half-width is the inscribed radius of the footprint: a route
   follower drives along the route, so what must pass a gap is the robot's width,
   not its circumscribed circle (which would close gaps a box robot drives through).
3. **Cheapest path.** Dijkstra (:func:`scipy.sparse.csgraph.dijkstra`) on the free
   cells, 8-connected; an edge costs its length times ``1 + clearance_cost · s``,
   where ``s`` falls from 1 at the inflated boundary to 0 at ``comfort`` more
   clearance: the route keeps to the middle of a gap and off walls when it can.
4. **Shortcut.** Greedily, each vertex is joined to the farthest later one whose
   straight segment keeps at least the clearance the grid path had between them
   (capped at the comfortable clearance), so shortcutting never brings the route
   closer to an obstacle than the cheapest path went.
5. **Speed.** Along the route each vertex allows ``v_max · max(cos φ, turn_floor)``
   for its turn angle φ, and the robot must be able to brake to it at ``a_max``:
   ``v(s) <= sqrt(v_c² + 2 a_max d)`` for every vertex a distance ``d`` ahead.

When no free path joins the start's cell and the goal's (a closed map), the route is
the straight segment: the follower's local avoidance is then all there is.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray
from pydantic.dataclasses import dataclass as pdataclass
from scipy.sparse import coo_matrix  # type: ignore[import-untyped]
from scipy.sparse.csgraph import dijkstra  # type: ignore[import-untyped]
from scipy.spatial import cKDTree  # type: ignore[import-untyped]

from iapf.core.params import STRICT, param

FloatArray = NDArray[np.float64]

#: The 8 grid neighbours (row, column steps) of a cell.
_NEIGHBOURS = ((0, 1), (1, 0), (1, 1), (1, -1))


@pdataclass(frozen=True, config=STRICT)
class RouteParams:
    """Parameters of the route (chosen once on BARN's even worlds, docs/planners.md)."""

    resolution: float = param(0.05, "m", "Grid cell size (BARN's 0.15 m cells, split in 3)", gt=0)
    border: float = param(1.0, "m", "Grid reaches this far past start, goal and obstacles", ge=0)
    margin: float = param(0.02, "m", "Clearance beyond the half-width a free cell needs", ge=0)
    comfort: float = param(
        0.25,
        "m",
        "Clearance beyond the inflated boundary at which the route cost stops rising",
        gt=0,
    )
    clearance_cost: float = param(
        3.0, "1", "Extra cost per metre at the inflated boundary (0 at comfort)", ge=0
    )
    turn_floor: float = param(
        0.25,
        "1",
        "Speed at a sharp corner, as a fraction of v_max (turns of 75 deg and more)",
        gt=0,
    )


@dataclass(frozen=True)
class ClearanceMap:
    """Clearance [m] from each cell centre of a grid to the nearest obstacle surface.

    Attributes
    ----------
    origin
        Centre of cell (0, 0) [m].
    resolution
        Cell size [m].
    clearance
        Shape (rows, columns); row ``i``, column ``j`` is the cell centred at
        ``origin + (j, i) · resolution``. A clearance past the map's cap (the
        clearance beyond which the route's cost no longer changes) may read inf.
    """

    origin: tuple[float, float]
    resolution: float
    clearance: FloatArray

    def cell(self, x: float, y: float) -> tuple[int, int]:
        """Row and column of the cell holding (x, y) [m], clipped to the grid."""
        rows, cols = self.clearance.shape
        j = round((x - self.origin[0]) / self.resolution)
        i = round((y - self.origin[1]) / self.resolution)
        return min(max(i, 0), rows - 1), min(max(j, 0), cols - 1)

    def centre(self, i: int, j: int) -> tuple[float, float]:
        """Centre of cell (i, j) [m]."""
        return self.origin[0] + j * self.resolution, self.origin[1] + i * self.resolution


class Discs:
    """Discs (``centres`` (K, 2) [m], ``radii`` (K,) [m]) to measure clearance against.

    Discs of one radius are searched together through a k-d tree (the nearest centre
    is the nearest surface among them), built once here, so a map of many equal cells
    costs O(P log K) a query of P points, not O(P K).
    """

    def __init__(self, centres: FloatArray, radii: FloatArray) -> None:
        self.centres, self.radii = centres, radii
        self._groups: list[tuple[float, FloatArray, Any]] = []
        self._loop = True
        if len(radii):
            sizes, which = np.unique(radii, return_inverse=True)
            self._loop = len(sizes) > _TREE_RADII or len(radii) < _TREE_DISCS
            if not self._loop:
                for k, r in enumerate(sizes.tolist()):
                    group = centres[which == k]
                    self._groups.append((r, group, cKDTree(group)))

    def clearance(self, points: FloatArray, cap: float = math.inf) -> FloatArray:
        """Distance from each point (P, 2) to the nearest disc surface [m] (inf with no
        disc); negative inside a disc. A distance above ``cap`` [m] may come back as
        inf (the search stops there: a caller that treats every clearance past ``cap``
        alike saves the rest)."""
        best = np.full(len(points), np.inf)
        if len(self.radii) == 0 or len(points) == 0:
            return best
        if self._loop:
            for (cx, cy), r in zip(self.centres, self.radii, strict=True):
                best = np.minimum(best, np.hypot(points[:, 0] - cx, points[:, 1] - cy) - r)
            return best
        for r, group, tree in self._groups:
            # a centre farther than cap + r + 1 cm: the surface is past cap (inf: no bound)
            _, nearest = tree.query(points, distance_upper_bound=cap + r + 0.01)
            found = np.flatnonzero(nearest < len(group))
            c = group[nearest[found]]  # the distance as the loop takes it, to the same rounding
            q = points[found]
            best[found] = np.minimum(
                best[found], np.hypot(q[:, 0] - c[:, 0], q[:, 1] - c[:, 1]) - r
            )
        return best


def surface_clearance(points: FloatArray, centres: FloatArray, radii: FloatArray) -> FloatArray:
    """Distance from each point (P, 2) to the nearest disc surface [m] (inf with no disc);
    negative inside a disc (:class:`Discs`, for one query)."""
    return Discs(centres, radii).clearance(points)


#: :class:`Discs` searches a k-d tree per radius from this many discs on, when they
#: come in at most :data:`_TREE_RADII` sizes (a map's cells: one size).
_TREE_DISCS, _TREE_RADII = 64, 8


def clearance_map(
    discs: Discs, corners: FloatArray, params: RouteParams, cap: float = math.inf
) -> ClearanceMap:
    """The clearance grid over the box spanned by ``corners`` (points, (P, 2)) and the
    obstacles, padded by ``params.border``; a clearance past ``cap`` [m] may read inf."""
    centres, radii = discs.centres, discs.radii
    pts = np.vstack([corners, centres - radii[:, None], centres + radii[:, None]])
    low = pts.min(axis=0) - params.border
    high = pts.max(axis=0) + params.border
    res = params.resolution
    cols = math.ceil((high[0] - low[0]) / res) + 1
    rows = math.ceil((high[1] - low[1]) / res) + 1
    gx, gy = np.meshgrid(low[0] + res * np.arange(cols), low[1] + res * np.arange(rows))
    flat = discs.clearance(np.column_stack((gx.ravel(), gy.ravel())), cap)
    return ClearanceMap((float(low[0]), float(low[1])), res, flat.reshape(rows, cols))


def grid_path(
    grid: ClearanceMap,
    start: tuple[float, float],
    goal: tuple[float, float],
    inflation: float,
    params: RouteParams,
) -> list[tuple[int, int]] | None:
    """Cells of the cheapest 8-connected path from the free cell nearest ``start`` to
    the free cell nearest ``goal`` (step 3 of the module docstring); None when the free
    cells do not join them (or there is no free cell)."""
    clear = grid.clearance
    rows, cols = clear.shape
    free = clear > inflation
    if not free.any():
        return None
    excess = np.clip((clear - inflation) / params.comfort, 0.0, 1.0)
    weight = 1.0 + params.clearance_cost * (1.0 - excess)  # per metre, on each cell
    index = np.arange(rows * cols).reshape(rows, cols)
    src: list[NDArray[Any]] = []
    dst: list[NDArray[Any]] = []
    cost: list[NDArray[Any]] = []
    for di, dj in _NEIGHBOURS:
        i0, i1 = max(0, -di), rows - max(0, di)
        j0, j1 = max(0, -dj), cols - max(0, dj)
        a = (slice(i0, i1), slice(j0, j1))
        b = (slice(i0 + di, i1 + di), slice(j0 + dj, j1 + dj))
        ok = free[a] & free[b]
        length = grid.resolution * math.hypot(di, dj)
        w = 0.5 * (weight[a] + weight[b]) * length
        src.append(index[a][ok])
        dst.append(index[b][ok])
        cost.append(w[ok])
    s, d, c = np.concatenate(src), np.concatenate(dst), np.concatenate(cost)
    graph = coo_matrix(
        (np.concatenate([c, c]), (np.concatenate([s, d]), np.concatenate([d, s]))),
        shape=(rows * cols, rows * cols),
    ).tocsr()
    first = _nearest_free(grid, free, start)
    last = _nearest_free(grid, free, goal)
    dist, pred = dijkstra(graph, indices=first, return_predecessors=True)
    if not math.isfinite(dist[last]):
        return None
    cells = [last]
    while cells[-1] != first:
        cells.append(int(pred[cells[-1]]))
    cells.reverse()
    return [(k // cols, k % cols) for k in cells]


def _nearest_free(grid: ClearanceMap, free: NDArray[np.bool_], point: tuple[float, float]) -> int:
    """Flat index of the free cell whose centre is nearest ``point``."""
    _rows, cols = free.shape
    i, j = grid.cell(*point)
    if free[i, j]:
        return int(i * cols + j)
    fi, fj = np.nonzero(free)
    k = int(np.argmin((fi - i) ** 2 + (fj - j) ** 2))
    return int(fi[k] * cols + fj[k])


def shortcut(points: FloatArray, discs: Discs, floor: float, step: float) -> FloatArray:
    """Step 4 of the module docstring: the polyline ``points`` (N, 2) with every vertex
    joined to the farthest later one whose segment keeps the clearance the polyline
    had between them, capped at ``floor`` [m]; segments are checked every ``step`` [m].

    The segments from a vertex are checked :data:`_BATCH` at a time in one query of
    ``discs`` (the first that fails ends the vertex's search, as one by one)."""
    if len(points) <= 2:
        return points
    # Every clearance is compared with at most ``floor``: past it, none need be exact.
    own = discs.clearance(points, floor)
    kept = [0]
    i = 0
    while i < len(points) - 1:
        j = i + 1
        need = min(floor, float(own[i]), float(own[j]))
        while j + 1 < len(points):
            ends = np.arange(j + 1, min(j + 1 + _BATCH, len(points)))
            needs = np.minimum.accumulate(np.minimum(need, own[ends]))
            clear = _segments_clear(points[i], points[ends], discs, step, floor) >= needs
            if clear.all():
                j, need = int(ends[-1]), float(needs[-1])
                continue
            first = int(np.argmin(clear))  # the first segment that fails
            if first:
                j, need = int(ends[first - 1]), float(needs[first - 1])
            break
        kept.append(j)
        i = j
    return points[kept]


#: Segments :func:`shortcut` checks in one query.
_BATCH = 16


def _segments_clear(
    a: FloatArray, ends: FloatArray, discs: Discs, step: float, cap: float
) -> FloatArray:
    """The least clearance [m] from ``discs`` over each segment from ``a`` to a row of
    ``ends`` (E, 2), sampled every ``step`` [m] or closer (both ends included); one past
    ``cap`` [m] may read inf (:meth:`Discs.clearance`)."""
    # Segment k takes n_k samples at t = i / (n_k - 1), i = 0 .. n_k - 1 (t = 1 last),
    # as np.linspace(0, 1, n_k) spaces them, all segments in one array.
    n = np.maximum(2, np.ceil(np.hypot(*(ends - a).T) / step).astype(np.intp) + 1)
    starts = np.cumsum(n) - n
    i = np.arange(int(n.sum())) - np.repeat(starts, n)
    t = (i * np.repeat(1.0 / (n - 1), n))[:, None]
    t[starts + n - 1] = 1.0
    points = a[None, :] * (1.0 - t) + np.repeat(ends, n, axis=0) * t
    least: FloatArray = np.minimum.reduceat(discs.clearance(points, cap), starts)
    return least


@dataclass(frozen=True)
class Route:
    """A polyline from the start to the goal, with its arc length and speed profile.

    Attributes
    ----------
    points
        Vertices (N, 2) [m], the start first and the goal last.
    s
        Arc length at each vertex [m].
    speed
        Speed allowed at each vertex [m/s] (turns and braking, step 5).
    found
        False when no free path joined start and goal (the straight segment).
    reach
        Clearance [m] within which an obstacle shapes the route: the robot's half-width
        plus the margin (a free cell's need) plus the comfort (where the cost of a cell
        stops rising). An obstacle added farther from the route than this changes
        neither its cells' freedom nor their cost.
    """

    points: FloatArray
    s: FloatArray
    speed: FloatArray
    found: bool
    reach: float = 0.0

    @property
    def length(self) -> float:
        """Total length [m]."""
        return float(self.s[-1])

    def at(self, s: float) -> tuple[float, float]:
        """The point at arc length ``s`` [m] (clipped to the route)."""
        s = min(max(s, 0.0), self.length)
        k = int(np.searchsorted(self.s, s, side="right")) - 1
        k = min(max(k, 0), len(self.s) - 2)
        span = float(self.s[k + 1] - self.s[k])
        u = 0.0 if span <= 0.0 else (s - float(self.s[k])) / span
        p, q = self.points[k], self.points[k + 1]
        return float(p[0] + u * (q[0] - p[0])), float(p[1] + u * (q[1] - p[1]))

    def project(self, x: float, y: float, low: float, high: float) -> float:
        """Arc length of the point of the route nearest (x, y), searched on [low, high]."""
        a = max(int(np.searchsorted(self.s, low, side="right")) - 1, 0)
        b = min(int(np.searchsorted(self.s, high, side="left")) + 1, len(self.s))
        p, q = self.points[a : b - 1], self.points[a + 1 : b]
        if len(p) == 0:
            return min(max(low, 0.0), self.length)
        d = q - p
        span = np.maximum((d * d).sum(axis=1), 1e-18)
        length = np.sqrt(span)
        # Each segment's part inside [low, high], as fractions of it.
        start = self.s[a : b - 1]
        u_low = np.clip((low - start) / length, 0.0, 1.0)
        u_high = np.clip((high - start) / length, 0.0, 1.0)
        u = ((x - p[:, 0]) * d[:, 0] + (y - p[:, 1]) * d[:, 1]) / span
        u = np.minimum(np.maximum(u, u_low), u_high)
        cx, cy = p[:, 0] + u * d[:, 0], p[:, 1] + u * d[:, 1]
        k = int(np.argmin((cx - x) ** 2 + (cy - y) ** 2))
        s = float(start[k] + u[k] * length[k])
        return min(max(s, low), high)

    def affected_by(self, centres: FloatArray, radii: FloatArray, low: float) -> bool:
        """Whether a disc (``centres`` (K, 2), ``radii`` (K,) [m]) comes within the
        route's ``reach`` of its part past arc length ``low`` [m]: only then can a route
        planned with the disc in the map differ from it there (obstacles added elsewhere
        leave its cost as it was and raise no other path's cost below it)."""
        if len(radii) == 0:
            return False
        a = max(int(np.searchsorted(self.s, low, side="right")) - 1, 0)
        ahead = np.vstack([self.at(low), self.points[a + 1 :]])
        if len(ahead) < 2:
            ahead = np.vstack([ahead, ahead])
        p, q = ahead[:-1], ahead[1:]
        d = q - p
        c = np.asarray(centres, dtype=float)[:, None, :]
        u = np.clip(((c - p) * d).sum(-1) / np.maximum((d * d).sum(-1), 1e-18), 0.0, 1.0)
        gap = np.hypot(*(c - (p + u[..., None] * d)).transpose(2, 0, 1)).min(axis=1) - radii
        return bool((gap < self.reach).any())

    def speed_at(self, s: float, v_now_cap: float, a_max: float) -> float:
        """The fastest speed at arc length ``s`` [m] from which the robot can brake at
        ``a_max`` [m/s²] to every vertex's speed ahead, capped at ``v_now_cap`` [m/s]."""
        ahead = self.s > s
        if not ahead.any():
            return v_now_cap
        d = self.s[ahead] - s
        return float(min(v_now_cap, np.sqrt(self.speed[ahead] ** 2 + 2.0 * a_max * d).min()))


def corner_speeds(points: FloatArray, v_max: float, turn_floor: float) -> FloatArray:
    """Speed allowed at each vertex [m/s]: ``v_max · max(cos φ, turn_floor)`` for the turn
    angle φ there; zero at the goal."""
    speed = np.full(len(points), v_max)
    if len(points) >= 3:
        d = np.diff(points, axis=0)
        h = np.arctan2(d[:, 1], d[:, 0])
        turn = np.abs((h[1:] - h[:-1] + math.pi) % (2.0 * math.pi) - math.pi)
        speed[1:-1] = v_max * np.maximum(np.cos(turn), turn_floor)
    speed[-1] = 0.0
    return speed


def plan_route(
    start: tuple[float, float],
    goal: tuple[float, float],
    centres: FloatArray,
    radii: FloatArray,
    half_width: float,
    v_max: float,
    params: RouteParams,
) -> Route:
    """The route from ``start`` to ``goal`` past discs (``centres`` (K, 2), ``radii``
    (K,)) for a robot ``2 · half_width`` wide [m] (module docstring)."""
    centres = np.asarray(centres, dtype=float).reshape(-1, 2)
    radii = np.asarray(radii, dtype=float).reshape(-1)
    ends = np.array([start, goal], dtype=float)
    inflation = half_width + params.margin
    found = False
    points = ends
    if len(radii):
        discs = Discs(centres, radii)
        # past inflation + comfort every cell is free and costs the same (grid_path)
        grid = clearance_map(discs, ends, params, inflation + params.comfort)
        cells = grid_path(grid, start, goal, inflation, params)
        if cells is not None:
            found = True
            path = np.array([grid.centre(i, j) for i, j in cells])
            points = np.vstack([ends[:1], path, ends[1:]])
            points = shortcut(points, discs, inflation + params.comfort, 0.5 * params.resolution)
    else:
        found = True
    seg = np.hypot(*np.diff(points, axis=0).T)
    keep = np.concatenate([[True], seg > 1e-9])
    keep[-1] = True
    points = points[keep]
    s = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(points, axis=0).T))])
    speed = corner_speeds(points, v_max, params.turn_floor)
    return Route(points, s, speed, found, inflation + params.comfort)
