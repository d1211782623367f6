"""The robustness study behind ``iapf study``: every planner on random scenes, both plants.

Scenes come from :mod:`iapf.batch.scenes` (each one certified solvable by its grid
search), stratified by obstacle count: ``scenes_per_count`` scenes for each count in
``[min_obstacles, max_obstacles]``, radii in ``[min_radius, max_radius]``, a fraction
of the obstacles moving. Scenes of count ``c`` come from seed ``seed + c``, so the
reported seed range (the default ``seed``) shares no scene with the tuning range
(:data:`TUNING_SEEDS`). Runs go through the batch engine (:func:`iapf.batch.run_batch`,
resumable, into a :class:`~iapf.batch.store.RunStore`), and the study adds what the
batch summary lacks: the path length against the grid's shortest path, and
planners that do not apply to a scene (``navigation-function`` outside sphere worlds)
left out of that planner's denominator rather than counted as failures.
"""

from __future__ import annotations

import csv
import heapq
import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np
from pydantic.dataclasses import dataclass as pdataclass

from iapf.batch.scenes import SceneConfig, generate_scenes, occupancy_grid
from iapf.batch.spec import RunSpec
from iapf.batch.summary import group_by, wilson_interval
from iapf.core.errors import IapfError
from iapf.core.outfile import open_output, write_output
from iapf.core.params import STRICT, param
from iapf.sim.record import RunRecord
from iapf.world.scenario import Scenario

#: Study seeds used while tuning ``iapf-robust`` and ``dwa`` (scene seeds 1001-1092);
#: the study reports others (2000 by default, and 3000 in docs/planners.md).
TUNING_SEEDS = (1000, 1020, 1040, 1060, 1080)


@pdataclass(frozen=True, config=STRICT)
class StudyConfig:
    """What the study runs."""

    seed: int = param(2000, "1", "Scenes of obstacle count c come from seed + c", ge=0)
    scenes_per_count: int = param(4, "1", "Scenes per obstacle count", ge=1)
    min_obstacles: int = param(1, "1", "Fewest obstacles", ge=1)
    max_obstacles: int = param(12, "1", "Most obstacles (inclusive)", ge=1)
    min_radius: float = param(0.2, "m", "Smallest obstacle radius", gt=0)
    max_radius: float = param(1.0, "m", "Largest obstacle radius", gt=0)
    moving_fraction: float = param(0.25, "1", "Probability that an obstacle moves", ge=0, le=1)
    max_speed: float = param(0.1, "m/s", "Largest speed of a moving obstacle", ge=0)
    time_limit: float = param(90.0, "s", "Time limit of each run", gt=0)
    grid_resolution: float = param(0.1, "m", "Cell of the solvability and shortest-path grid", gt=0)

    def scene_config(self, count: int) -> SceneConfig:
        """The scene settings for ``count`` obstacles (a 10 m x 10 m arena)."""
        return SceneConfig(
            min_obstacles=count,
            max_obstacles=count,
            min_radius=self.min_radius,
            max_radius=self.max_radius,
            moving_fraction=self.moving_fraction,
            max_speed=self.max_speed,
            time_limit=self.time_limit,
            grid_resolution=self.grid_resolution,
        )


def study_scenes(cfg: StudyConfig) -> list[Scenario]:
    """Every scene of the study, by obstacle count then index."""
    scenes: list[Scenario] = []
    for count in range(cfg.min_obstacles, cfg.max_obstacles + 1):
        scenes += generate_scenes(cfg.scene_config(count), cfg.scenes_per_count, cfg.seed + count)
    return scenes


def applies(planner: str, scenario: Scenario) -> bool:
    """Whether ``planner`` can run ``scenario`` at all (its factory accepts it)."""
    if planner != "navigation-function":
        return True
    from iapf.planners.navfn import NAVIGATION_FUNCTION, sphere_world
    from iapf.sim.declared import context_of, section_params

    try:
        sphere_world(context_of(scenario, section_params(NAVIGATION_FUNCTION, scenario)))
    except IapfError:
        return False
    return True


def study_specs(
    scenes: Sequence[Scenario], planners: Sequence[str], plants: Sequence[str], seed: int
) -> list[RunSpec]:
    """One run per scene x planner x plant, where the planner applies."""
    return [
        RunSpec(scenario=sc, planner=planner, plant=plant, seed=seed)
        for sc in scenes
        for planner in planners
        if applies(planner, sc)
        for plant in plants
    ]


def shortest_path_length(scenario: Scenario, cfg: SceneConfig) -> float:
    """Length of the shortest collision-free path from start to goal at t = 0 [m].

    An 8-connected search on :func:`iapf.batch.scenes.occupancy_grid` (obstacles grown
    by the footprint and half a cell diagonal), then shortened by line of sight against
    the obstacles grown by the footprint only, so the figure is close to the true
    any-angle shortest path (the raw grid path is up to ~8 % longer); ``inf`` if none.
    """
    blocked = occupancy_grid(
        scenario.obstacles,
        scenario.robot.footprint_radius,
        cfg.width,
        cfg.height,
        cfg.grid_resolution,
    )
    cells = _grid_path(blocked, cfg, scenario)
    if cells is None:
        return math.inf
    ny, nx = blocked.shape
    points = [(scenario.start.x, scenario.start.y)]
    points += [((j + 0.5) * cfg.width / nx, (i + 0.5) * cfg.height / ny) for i, j in cells]
    points.append((scenario.goal.x, scenario.goal.y))
    discs = [(o.centre, o.radius + scenario.robot.footprint_radius) for o in scenario.obstacles]
    return _pulled_length(points, discs)


def _grid_path(
    blocked: np.ndarray, cfg: SceneConfig, scenario: Scenario
) -> list[tuple[int, int]] | None:
    """Cells of the shortest 8-connected path (Dijkstra), or None."""
    ny, nx = blocked.shape
    sx, sy = cfg.width / nx, cfg.height / ny

    def cell(x: float, y: float) -> tuple[int, int]:
        return min(ny - 1, max(0, int(y / sy))), min(nx - 1, max(0, int(x / sx)))

    start, goal = cell(scenario.start.x, scenario.start.y), cell(scenario.goal.x, scenario.goal.y)
    steps = [(a, b, math.hypot(a * sy, b * sx)) for a in (-1, 0, 1) for b in (-1, 0, 1) if a or b]
    best = {start: 0.0}
    parent: dict[tuple[int, int], tuple[int, int]] = {}
    frontier = [(0.0, start)]
    while frontier:
        d, here = heapq.heappop(frontier)
        if here == goal:
            path = [here]
            while path[-1] in parent:
                path.append(parent[path[-1]])
            return path[::-1]
        if d > best[here]:
            continue
        for a, b, w in steps:
            nxt = (here[0] + a, here[1] + b)
            if not (0 <= nxt[0] < ny and 0 <= nxt[1] < nx) or blocked[nxt]:
                continue
            if d + w < best.get(nxt, math.inf):
                best[nxt] = d + w
                parent[nxt] = here
                heapq.heappush(frontier, (d + w, nxt))
    return None


def _clear(a: tuple[float, float], b: tuple[float, float], discs: Sequence[Any]) -> bool:
    """Whether segment a-b keeps out of every disc ``((cx, cy), radius)``."""
    ax, ay = a
    dx, dy = b[0] - ax, b[1] - ay
    length2 = dx * dx + dy * dy
    for (cx, cy), r in discs:
        t = (
            0.0
            if length2 == 0.0
            else max(0.0, min(1.0, ((cx - ax) * dx + (cy - ay) * dy) / length2))
        )
        if math.hypot(ax + t * dx - cx, ay + t * dy - cy) < r:
            return False
    return True


def _pulled_length(points: Sequence[tuple[float, float]], discs: Sequence[Any]) -> float:
    """Length of ``points`` after greedy line-of-sight shortcuts ("string pulling")."""
    total, here = 0.0, 0
    while here < len(points) - 1:
        nxt = len(points) - 1
        while nxt > here + 1 and not _clear(points[here], points[nxt], discs):
            nxt -= 1
        total += math.dist(points[here], points[nxt])
        here = nxt
    return total


@dataclass(frozen=True)
class StudyRow:
    """One planner x plant of the study (rates in [0, 1], times in s; ``failed``: runs
    that ended in an error or a fault rather than an outcome, counted in ``runs``)."""

    planner: str
    plant: str
    runs: int
    failed: int
    successes: int
    success_rate: float
    ci95_low: float
    ci95_high: float
    collision_rate: float
    time_to_goal_median_s: float
    path_ratio_median: float
    path_ratio_p90: float
    sensing: str = "truth"


def _median(values: Sequence[float], q: float = 0.5) -> float:
    finite = [v for v in values if math.isfinite(v)]
    return float(np.quantile(finite, q)) if finite else math.nan


def study_table(records: Sequence[RunRecord], shortest: dict[str, float]) -> list[StudyRow]:
    """The study's rows from the store's records and each scene's shortest path [m]."""
    out = []
    groups = group_by(records, lambda r: (r.planner, r.plant, r.sensing))
    for (planner, plant, sensing), group in groups.items():
        done = [r for r in group if r.done]
        n = len(group)  # a failed run (an exception) counts as not reached
        wins = sum(r.reached for r in done)
        low, high = wilson_interval(wins, n)
        reached = [r for r in done if r.reached]
        ratios = [r.number("d_trav_m") / shortest[r.scenario] for r in reached]
        out.append(
            StudyRow(
                planner=planner,
                plant=plant,
                runs=n,
                failed=n - len(done),
                successes=wins,
                success_rate=wins / n if n else math.nan,
                ci95_low=low,
                ci95_high=high,
                collision_rate=sum(r.collided for r in done) / n if n else math.nan,
                time_to_goal_median_s=_median([r.number("time_to_goal_s") for r in reached]),
                path_ratio_median=_median(ratios),
                path_ratio_p90=_median(ratios, 0.9),
                sensing=sensing,
            )
        )
    return out


@dataclass(frozen=True)
class CountRow:
    """Success of one planner x plant x sensing at one obstacle count (bounds of the
    95% Wilson interval rounded to 4 digits)."""

    planner: str
    plant: str
    sensing: str
    obstacles: int
    runs: int
    successes: int
    ci95_low: float
    ci95_high: float


def success_by_count(records: Sequence[RunRecord]) -> list[CountRow]:
    """Success per planner x plant x sensing x obstacle count, with Wilson intervals."""
    out = []
    key = group_by(records, lambda r: (r.planner, r.plant, r.sensing, r.n_obstacles))
    for (planner, plant, sensing, count), group in sorted(key.items()):
        wins = sum(r.reached for r in group)  # a failed run did not reach
        low, high = wilson_interval(wins, len(group))
        out.append(
            CountRow(
                planner=planner,
                plant=plant,
                sensing=sensing,
                obstacles=count,
                runs=len(group),
                successes=wins,
                ci95_low=round(low, 4),
                ci95_high=round(high, 4),
            )
        )
    return out


def markdown_table(table: Sequence[StudyRow]) -> str:
    """The study table as Markdown (what the README and docs/planners.md quote)."""
    lines = [
        "| planner | plant | runs | failed | success | 95 % CI | collisions "
        "| time to goal (median) | path / shortest (median, p90) |",
        "|---|---|---:|---:|---:|---|---:|---:|---|",
    ]
    for r in sorted(table, key=lambda r: (r.plant, -r.success_rate, r.planner, r.sensing)):
        name = r.planner if r.sensing == "truth" else f"{r.planner} ({r.sensing})"
        lines.append(
            f"| {name} | {r.plant} | {r.runs} | {r.failed} | {r.success_rate:.3f} | "
            f"{r.ci95_low:.3f}-{r.ci95_high:.3f} | {r.collision_rate:.3f} | "
            f"{r.time_to_goal_median_s:.1f} s | {r.path_ratio_median:.3f}, {r.path_ratio_p90:.3f} |"
        )
    return "\n".join(lines) + "\n"


def write_study(out: Path, records: Sequence[RunRecord], shortest: dict[str, float]) -> list[Path]:
    """Write ``study.csv``, ``study_by_count.csv``, ``study.md`` and the figure."""
    from iapf.batch.figures import success_vs_obstacles

    out.mkdir(parents=True, exist_ok=True)
    table = study_table(records, shortest)
    written = [out / "study.csv", out / "study_by_count.csv", out / "study.md"]
    _write_csv(written[0], [asdict(r) for r in table])
    _write_csv(written[1], [asdict(c) for c in success_by_count(records)])
    write_output(written[2], markdown_table(table))
    figure = success_vs_obstacles(records, out / "success_vs_obstacles.png")
    if figure is not None:
        written.append(figure)
    return written


def _write_csv(path: Path, records: Sequence[dict[str, Any]]) -> None:
    with open_output(path, newline="") as fh:
        if not records:
            return
        writer = csv.DictWriter(fh, fieldnames=list(records[0]))
        writer.writeheader()
        writer.writerows(records)


__all__ = ["StudyConfig", "study_scenes", "study_specs", "write_study"]
