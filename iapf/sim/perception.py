"""What a planner is shown under ``sensing: lidar``: obstacles extracted from the scans.

Each scan (:class:`iapf.world.lidar.Scan`, taken at the laser's rate) becomes circles:

1. **Clusters.** The returns, in beam order, split wherever two adjacent returns lie
   more than ``gap`` apart (or a beam between them returned nothing).
2. **Circles.** A cluster that an algebraic circle fit (Kåsa's least squares) explains
   with a radius in ``[fit_min_radius, fit_max_radius]``, a residual within
   ``fit_residual`` and a centre beyond the returns (seen from the sensor) is that
   circle, unless the border of the field of view cuts it (its arc ends where the
   laser stops looking, not where the obstacle does) or a beam of the scan went
   more than ``gap`` into its disc (the laser saw free space there: a wall of
   touching cylinders fits a large circle that reaches out beside the wall); any
   other cluster is covered
   by pieces of at most ``2 piece_radius`` along it, each the smallest circle about
   its mean that holds its returns, plus ``margin``. Only surfaces the laser saw
   become obstacles: nothing behind them.
3. **Tracks.** Circles are matched to the previous tracks by nearest centre within
   ``gate`` (greedy, closest pairs first). A track's velocity is the slope of its
   centres from the oldest within the last ``window`` seconds to the newest, reported
   once they span half the window and only when faster than ``moving_speed`` (else
   zero: static). Before that, a piece whose centre lies within ``piece_radius`` outside the circle
   of a static track last taken from a trusted fit is a part of that obstacle, seen
   whole before: it confirms the track and leaves its circle as it is. Unmatched
   circles start tracks; an unmatched track is kept for ``memory`` seconds
   while it lies outside the field of view or beyond the range (the laser cannot say
   it has gone), and dropped at once when the laser looks where it was.

The tracker assumes: obstacles move at constant velocity over ``window``; no two
obstacles come within ``gate`` of each other's track between scans; the shape of what
is seen changes little from scan to scan (a wall's pieces are re-cut each scan, and
the ``moving_speed`` floor keeps their jitter from reading as motion).

Obstacle positions are placed in the world by the laser's true pose (the sensor
rides on the real robot); with odometry the planner's own pose may drift from it.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray
from pydantic.dataclasses import dataclass as pydantic_dataclass
from scipy.spatial import cKDTree  # type: ignore[import-untyped]

from iapf.core.params import STRICT, param
from iapf.core.planning import ObstacleView
from iapf.core.raycast import first_hits
from iapf.world.lidar import LidarParams, Scan


@pydantic_dataclass(frozen=True, config=STRICT)
class PerceptionParams:
    """Scan-to-obstacle extraction and tracking (project choices [IAPF], one set for all
    scenes: sized from the laser's figures and BARN's 0.075 m cylinders, see docs/sensing.md)."""

    gap: float = param(
        0.12, "m", "Adjacent returns farther apart than this split clusters", gt=0, le=2.0
    )
    piece_radius: float = param(
        0.1, "m", "Largest circle a cluster's piece is covered by", gt=0, le=2.0
    )
    margin: float = param(0.02, "m", "Added to every covering piece's radius", ge=0, le=0.5)
    fit_min_radius: float = param(0.2, "m", "Smallest radius a circle fit is trusted at", gt=0)
    fit_max_radius: float = param(3.0, "m", "Largest radius a circle fit is trusted at", gt=0)
    fit_residual: float = param(
        0.03, "m", "Largest RMS distance of the returns from a trusted fit", gt=0
    )
    gate: float = param(0.3, "m", "Largest centre jump between scans of one track", gt=0)
    window: float = param(0.5, "s", "Time span of a track's velocity fit", gt=0, le=10.0)
    moving_speed: float = param(
        0.15, "m/s", "Track speeds below this are reported as zero (static)", ge=0
    )
    memory: float = param(
        3.0, "s", "How long a track out of the laser's view is kept", ge=0, le=60.0
    )


def clusters(scan: Scan, gap: float) -> list[NDArray[np.float64]]:
    """The scan's returns as world points [m], split into clusters (step 1)."""
    pts, starts, ends = _clustered(scan, gap)
    return [pts[s:e] for s, e in zip(starts.tolist(), ends.tolist(), strict=True)]


def _clustered(
    scan: Scan, gap: float
) -> tuple[NDArray[np.float64], NDArray[np.intp], NDArray[np.intp]]:
    """The returns as world points (M, 2) [m] in beam order, and where each cluster
    starts and ends in them (a break wherever a beam between two returns missed, or
    two adjacent returns lie more than ``gap`` apart)."""
    pts, _, starts, ends = _split(scan, gap)
    return pts, starts, ends


def _split(
    scan: Scan, gap: float
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.intp], NDArray[np.intp]]:
    """:func:`_clustered`, with the distance from each return to the next (M - 1,) [m]."""
    beam = scan.returns
    pts = scan.points()
    step = np.hypot(*(pts[1:] - pts[:-1]).T)
    breaks = (beam[1:] - beam[:-1] > 1) | (step > gap)
    starts = np.flatnonzero(np.concatenate([[len(beam) > 0], breaks]))
    ends = np.concatenate([starts[1:], [len(beam)]]).astype(np.intp)
    return pts, step, starts, ends


def _columns(x: NDArray[np.float64], y: NDArray[np.float64]) -> NDArray[np.float64]:
    """The array (N, 2) of columns ``x`` and ``y`` (N,) (``np.stack`` on the last axis)."""
    out = np.empty((len(x), 2))
    out[:, 0] = x
    out[:, 1] = y
    return out


def _ranges(starts: NDArray[np.intp], sizes: NDArray[np.intp]) -> NDArray[np.intp]:
    """The indices ``starts[k], ..., starts[k] + sizes[k] - 1`` of every k, in order."""
    total = int(sizes.sum())
    first = np.cumsum(sizes) - sizes
    return (np.arange(total) - np.repeat(first - starts, sizes)).astype(np.intp)


def _fits(
    pts: NDArray[np.float64], starts: NDArray[np.intp], ends: NDArray[np.intp]
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.bool_]]:
    """Kåsa's algebraic circle fit of each cluster ``pts[starts[k]:ends[k]]`` (at least
    three returns), all at once: centres (K, 2) [m], radii and RMS residuals (K, 2) [m],
    and whether the fit is a circle (not degenerate).

    Least squares of ``x² + y² = a x + b y + c`` about each cluster's mean (for the
    conditioning), through its 3 x 3 normal equations.
    """
    sizes = ends - starts
    index = _ranges(starts, sizes)
    first = np.cumsum(sizes) - sizes
    group = pts[index]
    mean = np.add.reduceat(group, first, axis=0) / sizes[:, None]
    u, v = (group - np.repeat(mean, sizes, axis=0)).T
    w = u * u + v * v
    # The sums of the products of (u, v, 1) with each other and with w, in one pass.
    sums = np.add.reduceat(
        np.stack([u * u, u * v, u, v * v, v, np.ones_like(u), u * w, v * w, w], axis=-1),
        first,
        axis=0,
    )
    gram = sums[:, [0, 1, 2, 1, 3, 4, 2, 4, 5]].reshape(-1, 3, 3)
    rhs = sums[:, 6:]
    good = np.abs(np.linalg.det(gram)) > 1e-18
    sol = np.zeros_like(rhs)
    if good.any():
        sol[good] = np.linalg.solve(gram[good], rhs[good][..., None])[..., 0]
    cu, cv = 0.5 * sol[:, 0], 0.5 * sol[:, 1]
    r2 = sol[:, 2] + cu * cu + cv * cv
    good &= r2 > 0.0
    r = np.sqrt(np.where(good, r2, 0.0))
    off = np.hypot(u - np.repeat(cu, sizes), v - np.repeat(cv, sizes)) - np.repeat(r, sizes)
    resid = np.sqrt(np.add.reduceat(off * off, first) / sizes)
    centre = mean + _columns(cu, cv)
    return centre, _columns(r, resid), good


def circles(
    scan: Scan, params: PerceptionParams
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The circles the scan shows (step 2): centres (M, 2) [m] and radii (M,) [m]."""
    centres, radii, _ = detections(scan, params)
    return centres, radii


def detections(
    scan: Scan, params: PerceptionParams
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.bool_]]:
    """The circles the scan shows (step 2): centres (M, 2) [m], radii (M,) [m], and
    which are trusted circle fits (the others: covering pieces).

    A cluster is fitted only when its ends lie at least ``fit_min_radius`` apart (a
    shorter arc pins no radius down); the covering pieces of all other clusters are
    made at once, vectorised.
    """
    pts, step, starts, ends = _split(scan, params.gap)
    centres: list[NDArray[np.float64]] = [np.zeros((0, 2))]
    radii: list[NDArray[np.float64]] = [np.zeros(0)]
    sensor = np.asarray(scan.origin[:2])
    last = np.maximum(ends - 1, starts)
    span = np.hypot(*(pts[last] - pts[starts]).T) if len(starts) else np.zeros(0)
    fitted = np.zeros(len(starts), dtype=bool)
    # A cluster cut by the border of the field of view is not fitted: its arc ends
    # where the laser stops looking, not where the obstacle does.
    beam = scan.returns
    cut = np.zeros(len(starts), dtype=bool)
    if len(starts):
        cut = (beam[starts] == 0) | (beam[ends - 1] == len(scan.ranges) - 1)
    whole = (ends - starts >= 5) & (span >= params.fit_min_radius) & ~cut
    tried = np.flatnonzero(whole)
    if len(tried):
        centre, size, good = _fits(pts, starts[tried], ends[tried])
        good &= _in_bounds(size, params)  # for all at once, before the per-fit checks
        kept: list[int] = []
        for n in np.flatnonzero(good).tolist():
            k = int(tried[n])
            seen = pts[starts[k] : ends[k]]
            if _trusted(centre[n], size[n], seen, sensor, params) and not _seen_through(
                centre[n], float(size[n, 0]), scan, params.gap
            ):
                kept.append(n)
                fitted[k] = True
        centres.append(centre[kept])
        radii.append(size[kept, 0])
    fits = sum(map(len, radii))
    rest = ~fitted
    if rest.any():
        pc, pr = _pieces(pts, step, starts[rest], ends[rest], params)
        centres.append(pc)
        radii.append(pr)
    radius = np.concatenate(radii)
    return np.concatenate(centres), radius, np.arange(len(radius)) < fits


def _pieces(
    pts: NDArray[np.float64],
    step: NDArray[np.float64],
    starts: NDArray[np.intp],
    ends: NDArray[np.intp],
    params: PerceptionParams,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Each cluster ``pts[starts[k]:ends[k]]`` cut into runs of at most ``2 piece_radius``
    along it (``step``: the distance from each point to the next); each run's mean and
    the distance to its farthest return plus ``margin`` (in cluster order, then along
    each cluster)."""
    sizes = ends - starts
    cluster = np.repeat(np.arange(len(starts)), sizes)
    index = _ranges(starts, sizes)
    group = pts[index]
    # The distance from the previous return; each cluster's distance along starts at
    # its first return.
    back = np.concatenate([[0.0], step])[index]
    first = np.cumsum(sizes) - sizes
    back[first] = 0.0
    along = np.cumsum(back)
    along -= np.repeat(along[first], sizes)
    piece = np.floor(along / (2.0 * params.piece_radius)).astype(np.int64)
    # The runs in order: the distance along grows within a cluster, so each run is a
    # stretch of consecutive returns and its label the count of run starts before it.
    start0 = np.concatenate([[True], (cluster[1:] != cluster[:-1]) | (piece[1:] != piece[:-1])])
    label = np.cumsum(start0) - 1
    count = np.bincount(label).astype(float)
    centre = _columns(
        np.bincount(label, group[:, 0]) / count, np.bincount(label, group[:, 1]) / count
    )
    # Each run's farthest return (its returns are consecutive).
    reach = np.maximum.reduceat(np.hypot(*(group - centre[label]).T), np.flatnonzero(start0))
    return centre, reach + params.margin


def _seen_through(centre: NDArray[np.float64], radius: float, scan: Scan, gap: float) -> bool:
    """Whether a beam of ``scan`` went more than ``gap`` [m] into the disc, or through
    it without a return: the laser saw free space where the circle would be (a wall
    of touching small cylinders fits a large circle whose disc reaches out beside
    the wall, over ground the laser saw empty)."""
    x, y, yaw = scan.origin
    enter = first_hits((x, y), scan.angles + yaw, centre[None, :], np.array([radius]), math.inf)
    looked = np.isfinite(enter)
    return bool(np.any(scan.ranges[looked] > enter[looked] + gap))


def _in_bounds(size: NDArray[np.float64], params: PerceptionParams) -> NDArray[np.bool_]:
    """Whether each fit's radius and RMS residual (``size`` (K, 2) [m]) lie within the
    bounds a trusted fit needs."""
    r, resid = size[:, 0], size[:, 1]
    ok: NDArray[np.bool_] = (
        (params.fit_min_radius <= r) & (r <= params.fit_max_radius) & (resid <= params.fit_residual)
    )
    return ok


def _trusted(
    centre: NDArray[np.float64],
    size: NDArray[np.float64],
    pts: NDArray[np.float64],
    sensor: NDArray[np.float64],
    params: PerceptionParams,
) -> bool:
    """Whether a circle fit (``centre``; ``size``: radius, RMS residual) stands for the
    cluster: radius and residual in bounds, and its centre beyond the returns as seen
    from the sensor (a convex side was seen)."""
    if not _in_bounds(size[None, :], params)[0]:
        return False
    seen = float(np.linalg.norm(pts.mean(axis=0) - sensor))
    return float(np.linalg.norm(centre - sensor)) > seen


def _pairs_within(
    a: NDArray[np.float64], b: NDArray[np.float64], gate: float
) -> tuple[NDArray[np.intp], NDArray[np.intp], NDArray[np.float64]]:
    """The pairs of a point of ``a`` (N, 2) and one of ``b`` (M, 2) at most ``gate`` [m]
    apart: their indices and distances [m] (through k-d trees, not the N x M table)."""
    found = cKDTree(a).sparse_distance_matrix(cKDTree(b), gate, output_type="ndarray")
    return found["i"].astype(np.intp), found["j"].astype(np.intp), found["v"]


def _greedy(
    ii: NDArray[np.intp],
    jj: NDArray[np.intp],
    dd: NDArray[np.float64],
    matched_track: NDArray[np.bool_],
    matched_det: NDArray[np.bool_],
) -> tuple[NDArray[np.intp], NDArray[np.intp]]:
    """Greedy matching of tracks to detections over the pairs ``(ii[k], jj[k])`` at
    distance ``dd[k]`` [m]: the pairs taken (track rows, detection indices) in the order
    taken, marked in ``matched_track`` and ``matched_det``.

    The pairs go closest first (ties in track, then detection order): greedy takes a
    pair when neither end is taken by a closer one. In rounds: each pair that comes
    first for both of its ends is the one greedy takes. The first round (each end the
    other's nearest) is taken whatever was marked before; later rounds only among ends
    still free.
    """
    # Sorted by track and detection, then stably by distance (as a lexsort of the three).
    order = np.argsort(ii * len(matched_det) + jj)
    order = order[np.argsort(dd[order], kind="stable")]
    ii, jj = ii[order], jj[order]
    rows: list[NDArray[np.intp]] = []
    cols: list[NDArray[np.intp]] = []
    rounds = 0
    while len(ii):
        if rounds:
            free = ~matched_track[ii] & ~matched_det[jj]
            ii, jj = ii[free], jj[free]
            if not len(ii):
                break
        rounds += 1
        both = _first_of(ii, len(matched_track)) & _first_of(jj, len(matched_det))
        taken_i, taken_j = ii[both], jj[both]
        matched_track[taken_i] = True
        matched_det[taken_j] = True
        rows.append(taken_i)
        cols.append(taken_j)
        if rounds == 1:
            ii, jj = ii[~both], jj[~both]
    if not rows:
        return np.zeros(0, dtype=np.intp), np.zeros(0, dtype=np.intp)
    return np.concatenate(rows), np.concatenate(cols)


def _pairs(rows: NDArray[np.float64]) -> tuple[tuple[float, float], ...]:
    """The rows of an (N, 2) array as pairs of floats."""
    x, y = rows.T.tolist()
    return tuple(zip(x, y, strict=True))


def _first_of(ends: NDArray[np.intp], n: int) -> NDArray[np.bool_]:
    """Whether each entry of ``ends`` (integers in ``[0, n)``) is its value's first."""
    at = np.arange(len(ends))
    first = np.full(n, len(ends))
    np.minimum.at(first, ends, at)
    flags: NDArray[np.bool_] = first[ends] == at
    return flags


class Tracker:
    """Tracks of the circles seen, scan after scan (step 3 of the module docstring).

    The tracks are held as arrays, one row each (centres, radii, when last seen, whether
    last taken from a trusted fit, velocities), and each track's centres over the last
    ``window`` seconds as a ring of rows: the laser scans at most at its rate, so a
    window holds at most ``window · rate + 1`` of them.
    """

    def __init__(self, lidar: LidarParams, params: PerceptionParams) -> None:
        self.lidar, self.params = lidar, params
        self._ring = math.floor(params.window * lidar.rate + 1e-9) + 2
        self.centres = np.zeros((0, 2))
        self.radii = np.zeros(0)
        self.seen = np.zeros(0)
        self.fitted = np.zeros(0, dtype=bool)
        self.velocities = np.zeros((0, 2))
        self._history = np.zeros((0, self._ring, 3))  # (t, x, y); t = -inf: empty
        self._head = np.zeros(0, dtype=np.intp)

    def update(self, scan: Scan) -> ObstacleView:
        """Take in one scan; the obstacles the planner is shown until the next."""
        p = self.params
        centres, radii, trusted = detections(scan, p)
        t = scan.stamp
        n_tracks, n_det = len(self.radii), len(radii)
        matched_track = np.zeros(n_tracks, dtype=bool)
        matched_det = np.zeros(n_det, dtype=bool)
        self._absorb(centres, trusted, t, matched_track, matched_det)
        if n_tracks and n_det:
            ii, jj, dd = _pairs_within(self.centres, centres, p.gate)
            rows, cols = _greedy(ii, jj, dd, matched_track, matched_det)
            if len(rows):
                self._move(rows, centres[cols], radii[cols], trusted[cols], t)
        # Kept: the matched tracks, and those seen lately that the laser did not look at.
        keep = matched_track.copy()
        recent = np.flatnonzero(~matched_track & (t - self.seen <= p.memory))
        if len(recent):
            keep[recent] = ~self._in_view(scan, recent)
        fresh = np.flatnonzero(~matched_det)
        history = np.full((len(fresh), self._ring, 3), -np.inf)
        history[:, 0, 0] = t
        history[:, 0, 1:] = centres[fresh]
        self.centres = np.concatenate([self.centres[keep], centres[fresh]])
        self.radii = np.concatenate([self.radii[keep], radii[fresh]])
        self.seen = np.concatenate([self.seen[keep], np.full(len(fresh), t)])
        self.fitted = np.concatenate([self.fitted[keep], trusted[fresh]])
        self.velocities = np.concatenate([self.velocities[keep], np.zeros((len(fresh), 2))])
        self._history = np.concatenate([self._history[keep], history])
        self._head = np.concatenate([self._head[keep], np.ones(len(fresh), dtype=np.intp)])
        return ObstacleView(
            _pairs(self.centres), tuple(self.radii.tolist()), _pairs(self.velocities)
        )

    def _absorb(
        self,
        centres: NDArray[np.float64],
        trusted: NDArray[np.bool_],
        t: float,
        matched_track: NDArray[np.bool_],
        matched_det: NDArray[np.bool_],
    ) -> None:
        """Pieces of a static fitted track's circle confirm it and leave it as it is.

        A piece whose centre lies within ``piece_radius`` outside the circle of a static
        track last taken from a trusted fit is a part of that obstacle seen whole before
        (typically its edge at the border of the field of view, or half hidden): it marks
        the track seen, without moving its centre to the piece's and its radius to the
        piece's. A piece inside several such circles is the first one's.
        """
        moving = (self.velocities[:, 0] != 0.0) | (self.velocities[:, 1] != 0.0)
        fits = np.flatnonzero(self.fitted & ~moving)
        pieces = np.flatnonzero(~trusted)
        if not len(fits) or not len(pieces):
            return
        circle = self.centres[fits]
        reach = self.radii[fits] + self.params.piece_radius
        gap = np.hypot(
            circle[:, None, 0] - centres[None, pieces, 0],
            circle[:, None, 1] - centres[None, pieces, 1],
        )
        inside = gap <= reach[:, None]
        taken = inside.any(axis=0)
        owner = fits[inside.argmax(axis=0)[taken]]
        matched_det[pieces[taken]] = True
        matched_track[owner] = True
        self.seen[owner] = t

    def _move(
        self,
        rows: NDArray[np.intp],
        centres: NDArray[np.float64],
        radii: NDArray[np.float64],
        trusted: NDArray[np.bool_],
        t: float,
    ) -> None:
        """Matched tracks take their new circles; each one's velocity is the slope of its
        centres from the oldest within ``window`` to now."""
        p = self.params
        self.centres[rows] = centres
        self.radii[rows] = radii
        self.seen[rows] = t
        self.fitted[rows] = trusted
        head = self._head[rows]
        self._history[rows, head, 0] = t
        self._history[rows, head, 1:] = centres
        self._head[rows] = (head + 1) % self._ring
        history = self._history[rows]
        stamps = np.where(t - history[..., 0] <= p.window, history[..., 0], np.inf)
        first = history[np.arange(len(rows)), stamps.argmin(axis=1)]
        span = t - first[:, 0]
        slow = span < 0.5 * p.window
        velocity = (centres - first[:, 1:]) / np.where(slow, 1.0, span)[:, None]
        still = slow | (np.hypot(velocity[:, 0], velocity[:, 1]) <= p.moving_speed)
        self.velocities[rows] = np.where(still[:, None], 0.0, velocity)

    def _in_view(self, scan: Scan, rows: NDArray[np.intp]) -> NDArray[np.bool_]:
        """For each of the tracks ``rows``, whether the laser looked at where it is (so
        it would have seen it)."""
        x, y, yaw = scan.origin
        centres, radii = self.centres[rows], self.radii[rows]
        dx, dy = centres[:, 0] - x, centres[:, 1] - y
        d = np.hypot(dx, dy)
        bearing = (np.arctan2(dy, dx) - yaw + math.pi) % (2 * math.pi) - math.pi
        looked = (d - radii <= self.lidar.range_max) & (np.abs(bearing) <= 0.5 * self.lidar.fov)
        if not looked.any():
            return looked
        # The beam toward it: if it returned nearer than the track, the track may be
        # hidden behind what it hit; keep it.
        angles = scan.angles
        step = (angles[-1] - angles[0]) / max(len(angles) - 1, 1)
        k = np.clip(np.rint((bearing - angles[0]) / step), 0, len(angles) - 1).astype(np.intp)
        seen: NDArray[np.bool_] = looked & ~(scan.ranges[k] < d - radii - self.params.gate)
        return seen
