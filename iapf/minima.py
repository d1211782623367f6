"""Local minima and other stationary points of a planner's potential, found numerically.

A potential-field planner follows ``F = -grad U`` (paper Eq. 9), so it can come to
rest wherever ``F`` vanishes. The goal should be the only such place; this module
finds the others before a run, so a user sees whether a scene will trap the robot.

Method
------
1. Evaluate ``U`` and ``F`` on a regular grid over the scene's bounding box (start,
   goal, obstacles at time ``t``, plus a margin) with :meth:`Planner.evaluate`.
2. **Minima**: interior grid points whose ``U`` is no higher than any of their 8
   neighbours (and lower than at least one, so plateaus are skipped; ties are kept
   because a symmetric scene can put a minimum exactly between two grid points).
   Each is refined by descent along the normalized force with an adaptive step
   (never longer than one grid cell, projected onto the box), then polished by a
   few Newton steps on ``F = 0`` when they lower ``|F|`` without raising ``U``.
   A candidate that wanders more than four cells was a grid artefact and is
   dropped; the rest must pass a ring test (``U`` no lower on a small circle).
3. **Stationary points that are not minima** (SAROG-type saddles on a symmetry
   line, where a unicycle driven along that line stalls although the point is not a
   minimum): interior grid points where ``|F|`` is a local minimum, refined by
   Newton's method on ``F = 0`` (Jacobian by central differences) and kept when
   ``|F|`` falls below a tolerance. Where Newton fails, descent on ``|F|^2`` finds
   near-zeros: weak local minima of ``|F|`` where the obstacles cancel nearly all
   of the goal's pull, which stall a unicycle just as well.
   The Hessian's eigenvalues tell saddles from minima (moved to the minima list)
   and maxima (dropped: obstacle peaks).
4. Duplicates are merged, points within the goal tolerance of the goal or on the
   box's edge are dropped, and each point gets a likely cause (GNRON, SAROG, SSOD,
   other) from which obstacles act on it.

Everything is NumPy; nothing here prints.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass
from typing import Any, Final, Literal, Protocol

import numpy as np
from numpy.typing import NDArray

from iapf.planners import FieldSample, make_planner
from iapf.scenario import Scenario

Bounds = tuple[float, float, float, float]
"""Axis-aligned box ``(x_min, x_max, y_min, y_max)`` [m]."""

Kind = Literal["minimum", "saddle", "degenerate", "near-stationary"]
Cause = Literal["gnron", "sarog", "ssod", "other"]

FloatArray = NDArray[np.float64]

#: Largest grid :func:`field_grid` builds by default (~0.2 s of field evaluation).
MAX_GRID_NODES: Final = 250_000


class FieldEvaluator(Protocol):
    """What this module needs from a planner: its name and a vectorized field."""

    name: str

    def evaluate(
        self,
        points: FloatArray,
        goal: tuple[float, float],
        obstacles: Sequence[tuple[float, float]],
    ) -> FieldSample:
        """Potential (N,) and force (N, 2) at ``points`` (N, 2) [m]."""
        ...


@dataclass(frozen=True, slots=True)
class CriticalPoint:
    """A point where the planner's force vanishes (or ``U`` has a local minimum).

    Attributes
    ----------
    x, y
        Position [m].
    potential
        ``U`` there (the planner's potential units).
    force_norm
        ``|F| = |grad U|`` there [potential units / m]; ~0 at a smooth stationary point.
    goal_distance
        Distance to the goal [m].
    kind
        ``"minimum"`` (a trap: the robot settles there), ``"saddle"`` (the robot
        stalls there only when it arrives along the stable direction, e.g. on a
        symmetry line), ``"degenerate"`` (``F = 0`` with a Hessian eigenvalue ~0) or
        ``"near-stationary"`` (``|F|`` has a local minimum that is not zero but is a
        small fraction of the goal's pull: the robot crawls or chatters there).
    cause
        Likely local-minimum form, from the obstacles that act on the point (those
        whose removal changes ``F`` there by more than 5 % of the goal's pull alone):
        ``"ssod"`` (two or more act), ``"sarog"`` (one acts and lies within 30° of the
        line from the point to the goal, nearer than the goal), ``"gnron"`` (an
        acting obstacle lies within the influence radius of the goal) or ``"other"``;
        tested in that order.
    clearance
        Distance from the point to the nearest obstacle's surface [m] (negative
        inside an obstacle; ``inf`` without obstacles or radii).
    """

    x: float
    y: float
    potential: float
    force_norm: float
    goal_distance: float
    kind: Kind
    cause: Cause
    clearance: float

    @property
    def position(self) -> tuple[float, float]:
        """``(x, y)`` [m]."""
        return (self.x, self.y)

    def to_dict(self) -> dict[str, Any]:
        """Plain-JSON view (``inf`` clearance becomes ``None``)."""
        data = asdict(self)
        data["clearance"] = self.clearance if math.isfinite(self.clearance) else None
        return data


@dataclass(frozen=True)
class FieldGrid:
    """A planner's field sampled on a regular grid.

    Attributes
    ----------
    xs, ys
        Grid coordinates [m], shapes (nx,) and (ny,).
    potential
        ``U`` at each node, shape (ny, nx) (row ``j`` is ``y = ys[j]``).
    force
        ``F`` at each node, shape (ny, nx, 2).
    """

    xs: FloatArray
    ys: FloatArray
    potential: FloatArray
    force: FloatArray

    @property
    def force_norm(self) -> FloatArray:
        """``|F|`` at each node, shape (ny, nx)."""
        return np.asarray(np.hypot(self.force[..., 0], self.force[..., 1]), dtype=float)

    @property
    def spacing(self) -> float:
        """The larger of the two grid steps [m]."""
        dx = float(self.xs[1] - self.xs[0]) if self.xs.size > 1 else 0.0
        dy = float(self.ys[1] - self.ys[0]) if self.ys.size > 1 else 0.0
        return max(dx, dy)


@dataclass(frozen=True)
class MinimaReport:
    """Every local minimum other than the goal, and the non-minimum stationary points.

    Attributes
    ----------
    scenario, planner
        Names.
    t
        Time at which the obstacles were placed [s].
    goal
        Goal position [m].
    bounds
        Searched box [m].
    resolution
        Grid step used [m].
    minima
        Local minima of ``U`` other than the goal, sorted by ``U`` (lowest first).
    stationary
        Saddles and degenerate points where ``|F| ~ 0`` that are not minima, sorted by ``U``.
    """

    scenario: str
    planner: str
    t: float
    goal: tuple[float, float]
    bounds: Bounds
    resolution: float
    minima: tuple[CriticalPoint, ...]
    stationary: tuple[CriticalPoint, ...]

    @property
    def traps(self) -> bool:
        """True when ``U`` has a local minimum other than the goal."""
        return bool(self.minima)

    def to_dict(self) -> dict[str, Any]:
        """Plain-JSON view of the report."""
        return {
            "scenario": self.scenario,
            "planner": self.planner,
            "t": self.t,
            "goal": list(self.goal),
            "bounds": list(self.bounds),
            "resolution": self.resolution,
            "minima": [p.to_dict() for p in self.minima],
            "stationary": [p.to_dict() for p in self.stationary],
        }


def scene_bounds(scenario: Scenario, *, t: float = 0.0, margin: float = 2.0) -> Bounds:
    """Bounding box of start, goal and obstacles (at time ``t`` [s]) plus ``margin`` [m]."""
    xs = [scenario.start.x, scenario.goal.x]
    ys = [scenario.start.y, scenario.goal.y]
    for obs in scenario.obstacles:
        cx, cy = obs.position(t)
        xs += [cx - obs.radius, cx + obs.radius]
        ys += [cy - obs.radius, cy + obs.radius]
    return (min(xs) - margin, max(xs) + margin, min(ys) - margin, max(ys) + margin)


def field_grid(
    planner: FieldEvaluator,
    goal: tuple[float, float],
    obstacles: Sequence[tuple[float, float]],
    bounds: Bounds,
    resolution: float,
    *,
    max_nodes: int = MAX_GRID_NODES,
) -> FieldGrid:
    """Sample ``U`` and ``F`` on a grid of step ~``resolution`` [m] covering ``bounds``.

    The box is split into a whole number of cells, so the step is at most
    ``resolution``; the grid includes the box's corners. A box so large that the
    grid would pass ``max_nodes`` nodes gets a coarser step instead (see
    :attr:`FieldGrid.spacing` for the step used).
    """
    if not (math.isfinite(resolution) and resolution > 0):
        raise ValueError(f"resolution must be a finite step > 0 m, got {resolution!r}")
    x0, x1, y0, y1 = bounds
    if not (x1 > x0 and y1 > y0):
        raise ValueError(f"empty bounds {bounds!r}")
    resolution = max(resolution, math.sqrt((x1 - x0) * (y1 - y0) / max_nodes))
    nx = max(3, math.ceil((x1 - x0) / resolution) + 1)
    ny = max(3, math.ceil((y1 - y0) / resolution) + 1)
    xs = np.linspace(x0, x1, nx)
    ys = np.linspace(y0, y1, ny)
    gx, gy = np.meshgrid(xs, ys)
    sample = planner.evaluate(np.column_stack([gx.ravel(), gy.ravel()]), goal, obstacles)
    u = np.asarray(sample.potential, dtype=float).reshape(ny, nx)
    f = np.asarray(sample.force, dtype=float).reshape(ny, nx, 2)
    return FieldGrid(xs, ys, u, f)


def _neighbour_stack(a: FloatArray) -> FloatArray:
    """The 8 neighbours of every interior node, shape (8, ny-2, nx-2)."""
    ny, nx = a.shape
    shifts = [(dj, di) for dj in (-1, 0, 1) for di in (-1, 0, 1) if (dj, di) != (0, 0)]
    return np.stack([a[1 + dj : ny - 1 + dj, 1 + di : nx - 1 + di] for dj, di in shifts])


def _local_minima_mask(a: FloatArray) -> NDArray[np.bool_]:
    """Interior nodes no higher than all 8 neighbours and lower than at least one."""
    mask = np.zeros(a.shape, dtype=bool)
    centre = a[1:-1, 1:-1]
    nb = _neighbour_stack(a)
    finite = np.isfinite(centre)
    mask[1:-1, 1:-1] = finite & np.all(centre <= nb, axis=0) & np.any(centre < nb, axis=0)
    return mask


class _Field:
    """Evaluations of one planner in one scene, with a box to stay inside."""

    def __init__(
        self,
        planner: FieldEvaluator,
        goal: tuple[float, float],
        obstacles: Sequence[tuple[float, float]],
        bounds: Bounds,
    ) -> None:
        self.planner = planner
        self.goal = goal
        self.obstacles = list(obstacles)
        self.lo = np.array([bounds[0], bounds[2]])
        self.hi = np.array([bounds[1], bounds[3]])

    def sample(self, p: FloatArray) -> tuple[FloatArray, FloatArray]:
        s = self.planner.evaluate(p, self.goal, self.obstacles)
        return np.asarray(s.potential, dtype=float), np.asarray(s.force, dtype=float)

    def clip(self, p: FloatArray) -> FloatArray:
        return np.asarray(np.clip(p, self.lo, self.hi), dtype=float)

    def jacobian(self, p: FloatArray, h: float) -> FloatArray:
        """``dF/dq`` by central differences, shape (M, 2, 2); ``H = -J``."""
        m = p.shape[0]
        ex, ey = np.array([h, 0.0]), np.array([0.0, h])
        _, f = self.sample(np.concatenate([p + ex, p - ex, p + ey, p - ey]))
        fxp, fxm, fyp, fym = f[:m], f[m : 2 * m], f[2 * m : 3 * m], f[3 * m :]
        return np.stack([(fxp - fxm) / (2.0 * h), (fyp - fym) / (2.0 * h)], axis=-1)

    def minimize_potential(self, p: FloatArray, cell: float, h: float) -> FloatArray:
        """Damped Newton (Levenberg-Marquardt) descent on ``U`` from each row of ``p``.

        The step solves ``(H + mu I) d = F`` with ``H`` the finite-difference Hessian
        (``-J``, symmetrized) and ``mu`` raised until ``H + mu I`` is positive
        definite; it is capped at one ``cell`` [m] and taken only when it lowers ``U``
        (then ``mu`` shrinks, else it grows). This follows narrow curved valleys,
        where plain gradient descent stalls.
        """

        def system(q: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
            u, f = self.sample(q)
            jac = self.jacobian(q, h)
            return u, -0.5 * (jac + np.transpose(jac, (0, 2, 1))), f

        def accept(value: FloatArray, trial: FloatArray) -> NDArray[np.bool_]:
            return np.asarray(trial < value)

        return _damped_newton(self, p, cell, system, accept)

    def minimize_residual(self, p: FloatArray, cell: float, h: float) -> FloatArray:
        """Levenberg-Marquardt on ``|F|^2 / 2``: to zeros of ``F`` or local minima of ``|F|``.

        Gauss-Newton matrix ``J^T J``, gradient ``J^T F``; the same damping and step
        cap as :meth:`minimize_potential`. Saddles of ``U`` are zeros of ``F``, so this
        finds them where descent on ``U`` cannot.
        """

        def system(q: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
            _, f = self.sample(q)
            jac = self.jacobian(q, h)
            value = np.einsum("mi,mi->m", f, f)
            return value, np.einsum("mki,mkj->mij", jac, jac), -np.einsum("mki,mk->mi", jac, f)

        def accept(value: FloatArray, trial: FloatArray) -> NDArray[np.bool_]:
            return np.asarray(trial < value)

        return _damped_newton(self, p, cell, system, accept)

    def attraction(self, p: FloatArray) -> FloatArray:
        """``|F|`` of the field without obstacles (the goal's pull alone) at ``p``."""
        f = self.planner.evaluate(p, self.goal, []).force
        return np.asarray(np.hypot(f[:, 0], f[:, 1]), dtype=float)

    def ring(self, p: FloatArray, radius: float, directions: int = 16) -> FloatArray:
        """``U(p + radius e_k) - U(p)`` for ``directions`` unit vectors, shape (M, directions)."""
        angles = np.linspace(0.0, 2.0 * np.pi, directions, endpoint=False)
        ring = radius * np.column_stack([np.cos(angles), np.sin(angles)])
        u0, _ = self.sample(p)
        around, _ = self.sample((p[:, None, :] + ring[None, :, :]).reshape(-1, 2))
        return np.asarray(around.reshape(p.shape[0], directions) - u0[:, None], dtype=float)

    def is_maximum(self, p: FloatArray, radius: float) -> NDArray[np.bool_]:
        """``U(p)`` no lower than anywhere on a ring of ``radius`` [m] around it."""
        return np.asarray(np.all(self.ring(p, radius) <= 0.0, axis=1))

    def is_minimum(self, p: FloatArray, radius: float) -> NDArray[np.bool_]:
        """``U(p)`` no higher than anywhere on a ring of ``radius`` [m] (to rounding)."""
        u0, _ = self.sample(p)
        slack = 1e-13 * np.maximum(1.0, np.abs(u0))
        return np.asarray(np.all(self.ring(p, radius) >= -slack[:, None], axis=1))

    def hessian_eigenvalues(self, p: FloatArray, h: float) -> FloatArray:
        """Eigenvalues of the symmetrized Hessian ``-(J + J^T)/2``, shape (M, 2), ascending."""
        jac = self.jacobian(p, h)
        hess = -0.5 * (jac + np.transpose(jac, (0, 2, 1)))
        return np.asarray(np.linalg.eigvalsh(hess), dtype=float)


def _damped_newton(
    field: _Field,
    p: FloatArray,
    cell: float,
    system: Callable[[FloatArray], tuple[FloatArray, FloatArray, FloatArray]],
    accept: Callable[[FloatArray, FloatArray], NDArray[np.bool_]],
    iterations: int = 100,
) -> FloatArray:
    """Vectorized damped Newton: ``system(q) -> (value, matrix A (M,2,2), descent b)``.

    Each step solves ``(A + mu I) d = b`` for the 2x2 systems at once, with ``mu``
    at least enough to make ``A + mu I`` positive definite, caps ``|d|`` at ``cell``
    [m] and keeps it where ``accept(value, trial value)``; ``mu`` shrinks by 3 after
    an accepted step and grows by 4 after a refused one. A point stops once its
    step falls below ``1e-10 cell``.
    """
    p = field.clip(np.asarray(p, dtype=float).copy())
    if not p.size:
        return p.reshape(0, 2)
    value, mat, rhs = system(p)
    scale = np.abs(mat).max(axis=(1, 2)) + 1e-300
    mu = 1e-4 * scale
    live = np.ones(p.shape[0], dtype=bool)
    eye = np.eye(2)
    for _ in range(iterations):
        if not live.any():
            break
        lam_min = np.linalg.eigvalsh(mat)[:, 0]
        shift = np.maximum(mu, -lam_min + 1e-9 * scale)
        step = np.linalg.solve(mat + shift[:, None, None] * eye, rhs[:, :, None])[:, :, 0]
        length = np.hypot(step[:, 0], step[:, 1])
        step *= np.minimum(1.0, cell / np.maximum(length, 1e-300))[:, None]
        trial = field.clip(p + step)
        t_value, t_mat, t_rhs = system(trial)
        ok = live & accept(value, t_value)
        p[ok], value[ok], mat[ok], rhs[ok] = trial[ok], t_value[ok], t_mat[ok], t_rhs[ok]
        mu = np.where(ok, mu / 3.0, mu * 4.0)
        live &= np.minimum(length, cell) > 1e-10 * cell
    return p


def _merge(
    points: FloatArray, key: FloatArray, radius: float, rank: FloatArray | None = None
) -> list[int]:
    """Indices kept after greedy merging within ``radius`` [m].

    Points are taken by increasing ``rank`` (default all equal), then increasing
    ``key``; a point within ``radius`` of one already kept is dropped.
    """
    rank = np.zeros(len(points)) if rank is None else rank
    kept: list[int] = []
    for i in np.lexsort((key, rank)):
        if all(math.dist(points[i], points[j]) > radius for j in kept):
            kept.append(int(i))
    return kept


def _cause(
    field: _Field,
    p: FloatArray,
    influence_radius: float | None,
) -> Cause:
    """Which obstacles act at ``p`` and how they sit relative to the goal."""
    obstacles = field.obstacles
    if not obstacles:
        return "other"
    pt = p[None, :]
    _, f_all = field.sample(pt)
    f_att = field.planner.evaluate(pt, field.goal, []).force[0]
    reference = max(float(np.hypot(*f_att)), 1e-12)
    acting: list[int] = []
    for k in range(len(obstacles)):
        rest = obstacles[:k] + obstacles[k + 1 :]
        f_without = field.planner.evaluate(pt, field.goal, rest).force[0]
        if float(np.hypot(*(f_all[0] - f_without))) > 0.05 * reference:
            acting.append(k)
    if len(acting) >= 2:
        return "ssod"
    goal = np.asarray(field.goal, dtype=float)
    to_goal = goal - p
    for k in acting:
        to_obs = np.asarray(obstacles[k], dtype=float) - p
        d_obs, d_goal = float(np.hypot(*to_obs)), float(np.hypot(*to_goal))
        if 0.0 < d_obs < d_goal:
            cos = float(to_obs @ to_goal) / (d_obs * d_goal)
            if cos > math.cos(math.radians(30.0)):
                return "sarog"
    if influence_radius is not None:
        for k in acting:
            if math.dist(obstacles[k], field.goal) <= influence_radius:
                return "gnron"
    return "other"


def find_critical_points(
    planner: FieldEvaluator,
    goal: tuple[float, float],
    obstacles: Sequence[tuple[float, float]],
    bounds: Bounds,
    *,
    resolution: float = 0.05,
    goal_tolerance: float = 0.1,
    radii: Sequence[float] = (),
    influence_radius: float | None = None,
    grid: FieldGrid | None = None,
    weak_fraction: float = 0.02,
) -> tuple[tuple[CriticalPoint, ...], tuple[CriticalPoint, ...]]:
    """Local minima of ``U`` other than the goal, and the other stationary points.

    Parameters
    ----------
    planner
        Anything with ``evaluate(points, goal, obstacles) -> FieldSample``.
    goal
        Goal position [m].
    obstacles
        Obstacle centres at the instant of interest [m].
    bounds
        Box to search [m]; points on its edge are not reported.
    resolution
        Grid step [m]; features narrower than about two cells can be missed.
    goal_tolerance
        Points within this distance of the goal are the goal, not traps [m].
    radii
        Obstacle radii [m], only for each point's ``clearance`` (same order as ``obstacles``).
    influence_radius
        The planner's influence radius ``r`` [m], used to recognise GNRON (an acting
        obstacle within ``r`` of the goal); ``None`` never classifies as GNRON.
    grid
        A precomputed :func:`field_grid` for the same scene (saves one evaluation).
    weak_fraction
        A local minimum of ``|F|`` that is not an exact zero is reported as
        ``"near-stationary"`` when ``|F|`` there is at most this fraction of the
        goal's pull alone (the obstacles cancel the rest); ``0`` disables this.

    Returns
    -------
    minima, stationary
        Each sorted by ``U`` (lowest first). See :class:`CriticalPoint`.
    """
    if grid is None:
        grid = field_grid(planner, goal, obstacles, bounds, resolution)
    cell = grid.spacing
    box = (float(grid.xs[0]), float(grid.xs[-1]), float(grid.ys[0]), float(grid.ys[-1]))
    field = _Field(planner, goal, obstacles, box)
    h_fd = 1e-5 * cell
    gx, gy = np.meshgrid(grid.xs, grid.ys)
    nodes = np.stack([gx, gy], axis=-1)

    minima_pts = _refined_minima(field, nodes[_local_minima_mask(grid.potential)], cell, h_fd)
    fnorm = grid.force_norm
    typical = float(np.median(fnorm)) if fnorm.size else 1.0
    exact, near_zero = _force_zeros(
        field,
        nodes[_local_minima_mask(fnorm)],
        cell,
        h_fd,
        force_tol=1e-6 * max(typical, 1e-12),
        weak_fraction=weak_fraction,
    )

    lam = field.hessian_eigenvalues(exact, h_fd) if exact.size else np.empty((0, 2))
    curvature_tol = 1e-6 * max(1.0, float(np.max(np.abs(lam)))) if lam.size else 0.0
    is_min = lam[:, 0] > curvature_tol
    is_max = lam[:, 1] < -curvature_tol
    # Newton can find minima the grid test missed (narrow valleys): add them.
    minima_pts = np.concatenate([minima_pts, exact[is_min]])
    other = ~is_min & ~is_max
    stat_kinds: list[Kind] = [
        "degenerate" if min(abs(a), abs(b)) <= curvature_tol else "saddle" for a, b in lam[other]
    ]
    stat_kinds += ["near-stationary"] * len(near_zero)
    stat_pts = np.concatenate([exact[other], near_zero])

    def build(pts: FloatArray, kinds: Sequence[Kind]) -> list[CriticalPoint]:
        if not pts.size:
            return []
        u, f = field.sample(pts)
        out: list[CriticalPoint] = []
        margin = 1e-9 * max(1.0, cell)
        # Of duplicates keep the lowest U for minima, the smallest |F| otherwise;
        # exact zeros first, so a near-stationary duplicate of a saddle merges into it.
        fn = np.hypot(f[:, 0], f[:, 1])
        rank = np.array([k == "near-stationary" for k in kinds], dtype=float)
        key = u if all(k == "minimum" for k in kinds) else fn
        for i in _merge(pts, key, 2.0 * cell, rank):
            p = pts[i]
            d_goal = math.dist(p, goal)
            on_edge = bool(np.any(p <= field.lo + margin) or np.any(p >= field.hi - margin))
            if d_goal <= goal_tolerance or on_edge:
                continue
            clear = math.inf
            for centre, radius in zip(obstacles, radii, strict=False):
                clear = min(clear, math.dist(p, centre) - radius)
            out.append(
                CriticalPoint(
                    x=float(p[0]),
                    y=float(p[1]),
                    potential=float(u[i]),
                    force_norm=float(fn[i]),
                    goal_distance=d_goal,
                    kind=kinds[i],
                    cause=_cause(field, p, influence_radius),
                    clearance=clear,
                )
            )
        return sorted(out, key=lambda c: c.potential)

    minima = build(minima_pts, ["minimum"] * len(minima_pts))
    stationary = [
        c
        for c in build(stat_pts, stat_kinds)
        # A point that merged onto a reported minimum is that minimum.
        if all(math.dist(c.position, m.position) > 2.0 * cell for m in minima)
    ]
    return tuple(minima), tuple(stationary)


def _refined_minima(field: _Field, cand: FloatArray, cell: float, h_fd: float) -> FloatArray:
    """Grid minimum candidates refined by damped Newton on ``U``, then a ring test.

    A candidate whose refinement wanders more than four cells was a grid artefact (a
    narrow valley or a flat saddle region, say); a true minimum it heads for has
    its own candidate. The ring test (``U`` no lower on a small circle) also
    accepts minima at kinks, where ``F`` need not vanish.
    """
    if not cand.size:
        return np.empty((0, 2))
    q = field.minimize_potential(cand, cell, h_fd)
    q = q[np.hypot(*(q - cand).T) <= 4.0 * cell]
    return q[field.is_minimum(q, 0.02 * cell)] if q.size else np.empty((0, 2))


def _force_zeros(
    field: _Field,
    cand: FloatArray,
    cell: float,
    h_fd: float,
    *,
    force_tol: float,
    weak_fraction: float,
) -> tuple[FloatArray, FloatArray]:
    """Exact zeros of ``F`` and near-zeros (weak local minima of ``|F|``) near ``cand``.

    Levenberg-Marquardt on ``|F|^2`` from each local minimum of the grid's ``|F|``.
    A run that ends with ``|F| <= force_tol`` is an exact zero, wherever it went (a
    zero on a flat direction can lie several cells from the nearest candidate).
    Otherwise it ended at a local minimum of ``|F|``: that is a near-stationary
    point when it lies within four cells of its candidate, ``|F|`` there is at most
    ``weak_fraction`` of the goal's pull alone, and it is not a maximum of ``U``
    (an obstacle's peak).
    """
    empty = np.empty((0, 2))
    if not cand.size:
        return empty, empty
    q = field.minimize_residual(cand, cell, h_fd)
    _, f = field.sample(q)
    fq = np.hypot(f[:, 0], f[:, 1])
    exact = fq <= force_tol
    weak = ~exact & (fq <= weak_fraction * field.attraction(q))
    weak &= np.hypot(*(q - cand).T) <= 4.0 * cell
    w = q[weak]
    if w.size:
        w = w[~field.is_maximum(w, 0.02 * cell)]
    return q[exact], w.reshape(-1, 2)


def scene_minima(
    scenario: Scenario,
    planner: str | FieldEvaluator,
    *,
    t: float = 0.0,
    resolution: float = 0.05,
    margin: float = 2.0,
) -> MinimaReport:
    """:func:`find_critical_points` for a scenario, its obstacles placed at time ``t``.

    Parameters
    ----------
    scenario
        The scene; its planner parameters and goal tolerance are used.
    planner
        A planner name (``tapf``, ``iapf``, ``iapf-literal``) or a planner object.
    t
        Time at which moving obstacles are placed [s].
    resolution
        Grid step [m] (coarser for very large scenes, see :func:`field_grid`).
    margin
        Margin around the scene's bounding box [m].
    """
    if isinstance(planner, str):
        planner = make_planner(planner, scenario.planners.tapf, scenario.planners.iapf)
    params = getattr(planner, "params", None)
    r = getattr(params, "r", None)
    influence = float(r) if isinstance(r, int | float) else None
    goal = (scenario.goal.x, scenario.goal.y)
    centres = scenario.obstacle_positions(t)
    bounds = scene_bounds(scenario, t=t, margin=margin)
    grid = field_grid(planner, goal, centres, bounds, resolution)
    minima, stationary = find_critical_points(
        planner,
        goal,
        centres,
        bounds,
        goal_tolerance=scenario.controller.goal_tolerance,
        radii=[o.radius for o in scenario.obstacles],
        influence_radius=influence,
        grid=grid,
    )
    return MinimaReport(
        scenario=scenario.name,
        planner=planner.name,
        t=t,
        goal=goal,
        bounds=bounds,
        resolution=grid.spacing,
        minima=minima,
        stationary=stationary,
    )
