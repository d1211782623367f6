"""Grid search and Newton / Levenberg-Marquardt refinement behind :mod:`iapf.analysis.minima`.

The public entry points are :func:`iapf.analysis.minima.find_critical_points` and
:func:`iapf.analysis.minima.scene_minima`; this module holds the numerical internals they
use (see :mod:`iapf.analysis.minima` for the method) and the types both modules share.

Everything is NumPy; nothing here prints.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import Literal, Protocol, cast

import numpy as np
from numpy.typing import NDArray

from iapf.core.errors import IapfError
from iapf.core.planners import FieldSample
from iapf.sim.registry import RegistryError, make_planner, offers_field, planner_names
from iapf.world.scenario import Scenario

Bounds = tuple[float, float, float, float]
"""Axis-aligned box ``(x_min, x_max, y_min, y_max)`` [m]."""

Kind = Literal["minimum", "saddle", "degenerate", "near-stationary"]
Cause = Literal["gnron", "sarog", "ssod", "other"]

FloatArray = NDArray[np.float64]


class FieldEvaluator(Protocol):
    """What the critical-point search needs from a planner: its name and a vectorized field."""

    name: str

    def evaluate(
        self,
        points: FloatArray,
        goal: tuple[float, float],
        obstacles: Sequence[tuple[float, float]],
    ) -> FieldSample:
        """Potential (N,) and force (N, 2) at ``points`` (N, 2) [m]."""
        ...


def field_planner(planner: str | object, scenario: Scenario) -> FieldEvaluator:
    """``planner`` (or the registered planner of that name) as a field to map.

    Raises
    ------
    IapfError
        The planner declares no field to map (a command planner, say), or its
        planner has no ``evaluate()`` although it declares one.
    """
    if isinstance(planner, str) and not offers_field(planner):
        raise IapfError(
            f"planner {planner!r} declares no potential field to map; planners that do: "
            f"{', '.join(field_planners())}"
        )
    built = make_planner(planner, scenario) if isinstance(planner, str) else planner
    if not callable(getattr(built, "evaluate", None)):
        name = getattr(built, "name", planner)
        raise IapfError(f"planner {name!r} has no potential field to map (no evaluate())")
    return cast(FieldEvaluator, built)


def field_planners() -> tuple[str, ...]:
    """The registered planners that declare a field to map (one that fails to load is
    left out: it says why when named)."""
    found = []
    for name in planner_names():
        try:
            if offers_field(name):
                found.append(name)
        except RegistryError:
            continue
    return tuple(found)


def has_field(planner: str, scenario: Scenario) -> bool:
    """True when the planner named ``planner`` declares a potential field and builds in
    ``scenario`` (False when it declares none, or refuses the scene)."""
    if not offers_field(planner):
        return False
    try:
        make_planner(planner, scenario)
    except IapfError:  # a field planner that refuses this scene
        return False
    return True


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


def _search(
    field: _Field,
    xs: FloatArray,
    ys: FloatArray,
    potential: FloatArray,
    fnorm: FloatArray,
    cell: float,
    *,
    weak_fraction: float,
) -> tuple[FloatArray, FloatArray, list[Kind]]:
    """Minima and other stationary points of a sampled field, before merging.

    Parameters
    ----------
    field
        The planner and scene, boxed to the grid.
    xs, ys
        Grid coordinates [m], shapes (nx,) and (ny,).
    potential, fnorm
        ``U`` and ``|F|`` at each node, shape (ny, nx).
    cell
        Grid step [m].
    weak_fraction
        As for :func:`iapf.analysis.minima.find_critical_points`.

    Returns
    -------
    minima
        Refined minima of ``U``, shape (M, 2) [m], duplicates included.
    stationary
        Saddles, degenerate zeros of ``F`` and near-zeros, shape (S, 2) [m].
    kinds
        The kind of each stationary point (``"saddle"``, ``"degenerate"`` or
        ``"near-stationary"``), length S.
    """
    h_fd = 1e-5 * cell
    gx, gy = np.meshgrid(xs, ys)
    nodes = np.stack([gx, gy], axis=-1)

    minima_pts = _refined_minima(field, nodes[_local_minima_mask(potential)], cell, h_fd)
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
    return minima_pts, stat_pts, stat_kinds
