"""The loop's side of ``sensing: lidar``: scans at the laser's rate, the view, the map.

:class:`LaserSight` stands between the plant and the planner. It scans
(:class:`iapf.sim.scanning.ScanningPlant`) whenever a laser period has passed, not
every control step, and shows the planner the tracked obstacles of the latest scan
(:mod:`iapf.sim.perception`) in place of the true ones: the planner contract is
unchanged.

A planner built by name is built from the scenario with no obstacles: nothing of the
truth reaches it. The planners that plan over a map when built
(:data:`iapf.sim.registry.MAP_PLANNERS`) are built instead from the map the scans have
made so far (:class:`ScanMap`, an occupancy grid), and built again every
``replan`` seconds while the map grows.
"""

from __future__ import annotations

import math

import numpy as np
from pydantic.dataclasses import dataclass as pydantic_dataclass

from iapf.core.params import STRICT, param
from iapf.core.planning import ObstacleView, Planner
from iapf.sim.perception import PerceptionParams, Tracker
from iapf.sim.registry import MAP_PLANNERS, make_planner
from iapf.sim.scanning import ScanningPlant
from iapf.world.lidar import Scan
from iapf.world.scenario import Obstacle, Scenario


@pydantic_dataclass(frozen=True, config=STRICT)
class MapParams:
    """The occupancy grid built from the scans ([IAPF] choices, docs/sensing.md)."""

    cell: float = param(0.05, "m", "Side of a grid cell", gt=0, le=1.0)
    hits: int = param(2, "1", "Returns in a cell before it counts as occupied", ge=1, le=100)
    replan: float = param(1.0, "s", "Map planners are rebuilt this often while the map grows", gt=0)


class ScanMap:
    """Occupied cells of a grid, from every scan's returns so far.

    A cell is occupied once ``hits`` returns have fallen in it (a lone noisy return
    does not mark it). Cells are never cleared: the map suits static scenes (a moving
    obstacle leaves its trail in it).
    """

    def __init__(self, params: MapParams) -> None:
        self.params = params
        self._counts: dict[tuple[int, int], int] = {}
        self.occupied: set[tuple[int, int]] = set()

    def add(self, scan: Scan) -> int:
        """Take in a scan's returns; the number of cells newly occupied."""
        pts = scan.points()
        if not len(pts):
            return 0
        cells, counts = np.unique(
            np.floor(pts / self.params.cell).astype(int), axis=0, return_counts=True
        )
        new = 0
        need = self.params.hits
        for (i, j), n in zip(cells.tolist(), counts.tolist(), strict=True):
            key = (i, j)
            total = self._counts.get(key, 0) + n
            self._counts[key] = total
            if total >= need and key not in self.occupied:
                self.occupied.add(key)
                new += 1
        return new

    def obstacles(self) -> tuple[Obstacle, ...]:
        """The occupied cells as circles holding them (centre, half diagonal)."""
        c = self.params.cell
        radius = c * math.sqrt(0.5)
        return tuple(
            Obstacle.model_construct(centre=((i + 0.5) * c, (j + 0.5) * c), radius=radius)
            for i, j in sorted(self.occupied)
        )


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
        self.map = ScanMap(MapParams())
        self.tracker = Tracker(scenario.lidar, PerceptionParams())
        self.period = scenario.lidar.period
        self.planner = planner if not isinstance(planner, str) else self._build()
        self.latest: Scan | None = None
        self.scans = 0
        self._plant: ScanningPlant | None = None
        self._next = 0.0
        self._replan_at = 0.0
        self._grown = False
        self._view = ObstacleView((), (), ())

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
            self._grown |= self.map.add(scan) > 0
            while self._next <= t + 1e-9:
                self._next += self.period
            if self.name in MAP_PLANNERS and self._grown and t + 1e-9 >= self._replan_at:
                self.planner = self._build()
                self._grown = False
                self._replan_at = t + self.map.params.replan
        return self._view

    def extras(self) -> dict[str, float]:
        """Figures for the run record: scans taken, obstacles shown last, cells mapped."""
        return {
            "lidar_scans": float(self.scans),
            "lidar_obstacles_shown": float(self._view.size),
            "lidar_map_cells": float(len(self.map.occupied)),
        }

    def _build(self) -> Planner:
        assert self.name is not None
        known = self.map.obstacles() if self.name in MAP_PLANNERS else ()
        return make_planner(self.name, self.scenario.model_copy(update={"obstacles": known}))
