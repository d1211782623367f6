"""The loop's side of ``sensing: lidar``: scans at the laser's rate, the view, the map.

:class:`LaserSight` stands between the plant and the planner. It scans
(:class:`iapf.sim.scanning.ScanningPlant`) whenever a laser period has passed, not
every control step, and shows the planner the tracked obstacles of the latest scan
(:mod:`iapf.sim.perception`) in place of the true ones: the planner contract is
unchanged.

A planner built by name is built from the scenario with no obstacles: nothing of the
truth reaches it. The planners that declare they need a map
(:func:`iapf.sim.registry.needs_map`) are built instead from the map the scans have
made so far (:class:`ScanMap`, an occupancy grid), and built again from where the
robot is then (the pose the latest scan was taken from): a route planned again runs
from the robot to the goal, not from the scenario's start, so its follower's progress
starts where the robot is. When it is built again:

- a planner that can say whether new obstacles could change what it planned
  (:class:`RoutePlanner`; the route followers: whether a cell occupied since comes
  within the clearance that shapes the route ahead,
  :meth:`iapf.planners.route.plan.Route.affected_by`) is built again when one does, checked
  after every scan;
- any other map planner, whenever the map has grown;

either at most once every ``replan`` seconds. Cells are only ever added, and an
obstacle raises only the cost of cells near it, so a route no new cell comes near is
still the one that would be planned: it is planned again when the map says it could
change, not on a clock.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np
from numpy.typing import NDArray
from pydantic.dataclasses import dataclass as pydantic_dataclass

from iapf.core.params import STRICT, param
from iapf.core.planning import ObstacleView, Planner
from iapf.sim.perception import PerceptionParams, Tracker
from iapf.sim.registry import make_planner, needs_map
from iapf.sim.scanning import ScanningPlant
from iapf.world.lidar import LidarModel, Scan
from iapf.world.scenario import Obstacle, Pose, Scenario


@pydantic_dataclass(frozen=True, config=STRICT)
class MapParams:
    """The occupancy grid built from the scans ([IAPF] choices, docs/sensing.md)."""

    cell: float = param(0.05, "m", "Side of a grid cell", gt=0, le=1.0)
    hits: int = param(2, "1", "Returns in a cell before it counts as occupied", ge=1, le=100)
    replan: float = param(
        1.0, "s", "A map planner is built again at most this often (module docstring)", gt=0
    )


class ScanMap:
    """Occupied cells of a grid, from every scan's returns so far.

    A cell is occupied once ``hits`` returns have fallen in it (a lone noisy return
    does not mark it). Cells are never cleared: the map suits static scenes (a moving
    obstacle leaves its trail in it).

    The returns each cell has had are kept as two arrays, every cell hit so far by its
    key (one integer per cell, row-major over a 2^31-wide band) in increasing order and
    its count, so that a scan is taken in with a few array operations, not one step per
    cell.
    """

    def __init__(self, params: MapParams) -> None:
        self.params = params
        self._keys = np.zeros(0, dtype=np.int64)
        self._counts = np.zeros(0, dtype=np.int64)
        self.occupied: set[tuple[int, int]] = set()
        self._circles: dict[tuple[int, int], Obstacle] = {}  # made once per cell

    def add(self, scan: Scan) -> list[tuple[int, int]]:
        """Take in a scan's returns; the cells newly occupied (in increasing key order)."""
        pts = scan.points()
        if not len(pts):
            return []
        ij = np.floor(pts / self.params.cell).astype(np.int64)
        unique = np.unique((ij[:, 0] << 32) + ij[:, 1], return_counts=True)
        keys: NDArray[np.int64] = unique[0]
        counts: NDArray[np.intp] = unique[1]
        at: NDArray[np.intp] = np.searchsorted(self._keys, keys)
        known: NDArray[np.bool_] = at < len(self._keys)
        known[known] = self._keys[at[known]] == keys[known]
        before = np.zeros(len(keys), dtype=np.int64)
        before[known] = self._counts[at[known]]
        total = before + counts
        self._counts[at[known]] = total[known]
        fresh = ~known
        if fresh.any():
            self._keys = np.insert(self._keys, at[fresh], keys[fresh])
            self._counts = np.insert(self._counts, at[fresh], total[fresh])
        # Counts only grow: a cell is newly occupied when its count reaches ``hits``.
        need = self.params.hits
        now = keys[(before < need) & (total >= need)]
        if not len(now):
            return []
        high = 1 << 31
        col = ((now + high) & 0xFFFFFFFF) - high  # key = row * 2^32 + col, |col| < 2^31
        rows, cols = ((now - col) >> 32).tolist(), col.tolist()
        new = list(zip(rows, cols, strict=True))
        self.occupied.update(new)
        return new

    def discs(
        self, cells: list[tuple[int, int]]
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Centres (K, 2) [m] and radii (K,) [m] of the circles holding these cells (as
        :meth:`obstacles` makes them)."""
        c = self.params.cell
        centres = (np.asarray(cells, dtype=float).reshape(-1, 2) + 0.5) * c
        return centres, np.full(len(centres), c * math.sqrt(0.5))

    def obstacles(self) -> tuple[Obstacle, ...]:
        """The occupied cells as circles holding them (centre, half diagonal)."""
        c = self.params.cell
        radius = c * math.sqrt(0.5)
        made = self._circles
        for i, j in self.occupied.difference(made):
            made[i, j] = Obstacle.model_construct(
                centre=((i + 0.5) * c, (j + 0.5) * c), radius=radius
            )
        return tuple(made[cell] for cell in sorted(self.occupied))


#: The scan log keeps one scan in this many seconds [s] (animations draw 10 frames a
#: second: :class:`iapf.report.animation.AnimationSettings`).
LOG_PERIOD = 0.1


@dataclass(frozen=True, eq=False)  # arrays: identity equality
class ScanLog:
    """Scans of one run as drawn beside it: one in every :data:`LOG_PERIOD` seconds.

    Attributes
    ----------
    t
        Stamps of the logged scans [s], shape (S,), increasing.
    points
        Each logged scan's returns in the world [m], (M_i, 2) each.
    views
        What perception showed the planner after each logged scan.
    """

    t: NDArray[np.float64]
    points: tuple[NDArray[np.float32], ...]
    views: tuple[ObstacleView, ...]

    def index_at(self, t: float) -> int | None:
        """The last logged scan at or before ``t`` [s] (None before the first)."""
        k = int(np.searchsorted(self.t, t + 1e-9, side="right")) - 1
        return k if k >= 0 else None


@runtime_checkable
class RoutePlanner(Protocol):
    """A map planner that can say whether new obstacles could change what it planned."""

    def affected_by(self, centres: NDArray[np.float64], radii: NDArray[np.float64]) -> bool:
        """Whether these discs (centres (K, 2), radii (K,) [m]) could change its plan ahead."""
        ...


class LaserSight:
    """What the planner sees in one run under ``sensing: lidar`` (module docstring).

    Parameters
    ----------
    scenario
        The run's scenario (its laser, and its settings for the planner).
    planner
        A registered planner name (built here, without the truth), or a planner
        already built (used as it is).
    """

    def __init__(self, scenario: Scenario, planner: Planner | str) -> None:
        self.scenario = scenario
        self.name = planner if isinstance(planner, str) else None
        self.mapped = self.name is not None and needs_map(self.name)
        self.map = ScanMap(MapParams())
        self.tracker = Tracker(scenario.lidar, PerceptionParams())
        self.period = scenario.lidar.period
        self.latest: Scan | None = None
        self.builds = 0
        self._mount = LidarModel(scenario.lidar, scenario.robot)  # the sensor on the base
        self.planner = planner if not isinstance(planner, str) else self._build()
        self.scans = 0
        self._plant: ScanningPlant | None = None
        self._next = 0.0
        self._replan_at = 0.0
        self._fresh: list[tuple[int, int]] = []  # cells occupied since the last build
        self._view = ObstacleView((), (), ())
        self._log: list[tuple[float, NDArray[np.float32], ObstacleView]] = []

    def attach(self, plant: ScanningPlant) -> None:
        """Scan with ``plant`` (after its reset)."""
        self._plant = plant
        self._next = 0.0

    def view(self, t: float) -> ObstacleView:
        """The obstacles shown at time ``t`` [s], scanning first when a period has passed."""
        if t + 1e-9 >= self._next and self._plant is not None:
            scan = self._plant.scan()
            self.latest = scan
            self.scans += 1
            self._view = self.tracker.update(scan)
            if not self._log or scan.stamp - self._log[-1][0] >= LOG_PERIOD - 1e-9:
                self._log.append((scan.stamp, scan.points().astype(np.float32), self._view))
            fresh = self.map.add(scan)
            while self._next <= t + 1e-9:
                self._next += self.period
            if self.mapped:
                self._fresh.extend(fresh)
                self._maybe_rebuild(t)
        return self._view

    def _maybe_rebuild(self, t: float) -> None:
        """Build the map planner again if the map asks for it (module docstring)."""
        if not self._fresh:
            return
        if isinstance(self.planner, RoutePlanner) and not self.planner.affected_by(
            *self.map.discs(self._fresh)
        ):
            self._fresh = []  # checked against this plan: they will never change it
            return
        if t + 1e-9 >= self._replan_at:
            self.planner = self._build()
            self._fresh = []
            self._replan_at = t + self.map.params.replan

    def extras(self) -> dict[str, float]:
        """Figures for the run record: scans taken, obstacles shown last, cells mapped."""
        return {
            "lidar_scans": float(self.scans),
            "lidar_obstacles_shown": float(self._view.size),
            "lidar_map_cells": float(len(self.map.occupied)),
            "lidar_plans": float(self.builds),
        }

    def log(self) -> ScanLog:
        """The logged scans so far (:class:`ScanLog`)."""
        return ScanLog(
            np.asarray([t for t, _, _ in self._log], dtype=float),
            tuple(pts for _, pts, _ in self._log),
            tuple(v for _, _, v in self._log),
        )

    def _build(self) -> Planner:
        assert self.name is not None
        self.builds += 1
        if not self.mapped:
            return make_planner(self.name, self.scenario.model_copy(update={"obstacles": ()}))
        update: dict[str, object] = {"obstacles": self.map.obstacles()}
        if self.latest is not None:  # planned again: from where the robot is now
            x, y, theta = self._mount.base(self.latest.origin)
            update["start"] = Pose.model_construct(x=x, y=y, theta=theta)
        return make_planner(self.name, self.scenario.model_copy(update=update))
