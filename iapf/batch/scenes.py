"""A seeded random-scene generator that keeps only scenes with a collision-free path.

Scenes live in a rectangular arena ``[0, width] × [0, height]`` [m]. The start is
drawn near the left edge and the goal near the right edge, so every scene asks the
robot to cross the arena; obstacles are drawn uniformly inside it, kept apart by
``min_gap`` (surface to surface) and away from the start and goal by
``endpoint_clearance`` (obstacle surface to robot footprint). A scene is kept only
if :func:`path_exists` (a grid search) finds a path for the robot's footprint inside the arena among
the obstacles as placed at t = 0 (for moving obstacles that is the one instant a path
is certified for). Scene k of seed S comes from child k of ``SeedSequence(S)``, so it
does not depend on how many scenes are drawn.
"""

from __future__ import annotations

import heapq
import math
from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray
from pydantic.dataclasses import dataclass

from iapf.batch.errors import SceneGenerationError
from iapf.core.errors import FieldValueError
from iapf.core.params import STRICT, param
from iapf.world.bounds import check_run_length
from iapf.world.caps import MAX_ARENA_M, MAX_ATTEMPTS, MAX_GRID_CELLS, MAX_OBSTACLES
from iapf.world.robot import RobotSpec
from iapf.world.scenario import Goal, Obstacle, Pose, Scenario
from iapf.world.settings import MAX_TIME_LIMIT, PhysicsParams, SimulationParams


@dataclass(frozen=True, config=STRICT)
class SceneConfig:
    """What random scenes look like."""

    width: float = param(10.0, "m", "Arena extent along x", gt=0, le=MAX_ARENA_M)
    height: float = param(10.0, "m", "Arena extent along y", gt=0, le=MAX_ARENA_M)
    min_obstacles: int = param(1, "1", "Fewest obstacles in a scene", ge=0, le=MAX_OBSTACLES)
    max_obstacles: int = param(
        8, "1", "Most obstacles in a scene (inclusive)", ge=0, le=MAX_OBSTACLES
    )
    min_radius: float = param(0.3, "m", "Smallest obstacle radius", gt=0)
    max_radius: float = param(0.7, "m", "Largest obstacle radius", gt=0)
    min_gap: float = param(0.5, "m", "Smallest surface-to-surface gap between obstacles", ge=0)
    endpoint_clearance: float = param(
        1.0, "m", "Smallest gap between an obstacle and the robot's footprint at start/goal", ge=0
    )
    edge_band: float = param(
        1.5, "m", "Start within this of x = 0, goal within this of x = width", gt=0
    )
    moving_fraction: float = param(0.0, "1", "Probability that an obstacle moves", ge=0, le=1)
    max_speed: float = param(0.1, "m/s", "Largest speed of a moving obstacle", ge=0)
    time_limit: float = param(
        60.0, "s", "Simulation time limit of the generated scenarios", gt=0, le=MAX_TIME_LIMIT
    )
    grid_resolution: float = param(0.1, "m", "Cell size of the path-check occupancy grid", gt=0)
    max_attempts: int = param(1000, "1", "Draws per scene before giving up", ge=1, le=MAX_ATTEMPTS)

    def __post_init__(self) -> None:
        if self.max_obstacles < self.min_obstacles:
            raise ValueError("max_obstacles must be >= min_obstacles")
        if self.max_radius < self.min_radius:
            raise ValueError("max_radius must be >= min_radius")
        cells = (self.width / self.grid_resolution) * (self.height / self.grid_resolution)
        if cells > MAX_GRID_CELLS:
            raise ValueError(
                f"grid_resolution {self.grid_resolution:g} m makes {cells:.3g} grid cells; "
                f"at most {MAX_GRID_CELLS:,} are allowed (raise grid_resolution)"
            )
        if 2 * self.edge_band > self.width:
            raise ValueError("edge_band must be at most half the width")
        try:  # the scenes' runs keep the default timing: they must respect the run bounds
            check_run_length(SimulationParams(time_limit=self.time_limit), PhysicsParams())
        except FieldValueError as exc:
            raise ValueError(f"time_limit {self.time_limit:g} s: {exc.message}") from None


def occupancy_grid(
    obstacles: Sequence[Obstacle],
    inflate: float,
    width: float,
    height: float,
    resolution: float,
) -> NDArray[np.bool_]:
    """Cells (rows along y, columns along x) blocked for a robot of radius ``inflate``.

    A cell is blocked when its centre is closer than ``radius + inflate + half a cell
    diagonal`` [m] to an obstacle's centre, so any path through free cells (moving
    between edge-adjacent cells) keeps the footprint clear of every obstacle.
    """
    nx = max(1, math.ceil(width / resolution))
    ny = max(1, math.ceil(height / resolution))
    xs = (np.arange(nx) + 0.5) * (width / nx)
    ys = (np.arange(ny) + 0.5) * (height / ny)
    gx, gy = np.meshgrid(xs, ys)
    pad = 0.5 * math.hypot(width / nx, height / ny)
    blocked = np.zeros((ny, nx), dtype=bool)
    for obs in obstacles:
        reach = obs.radius + inflate + pad
        blocked |= (gx - obs.centre[0]) ** 2 + (gy - obs.centre[1]) ** 2 < reach * reach
    return blocked


def path_exists(scenario: Scenario, width: float, height: float, resolution: float) -> bool:
    """Grid search for a collision-free path from start to goal at t = 0.

    The robot (its footprint radius inflates the obstacles, see :func:`occupancy_grid`)
    must stay inside ``[0, width] × [0, height]`` [m]; moves are to edge-adjacent
    cells of size ``resolution`` [m]. The search expands the free cell nearest the
    goal first (greedy best-first, Manhattan distance): as complete as breadth-first
    search, since it only stops at the goal or once every reachable cell is seen,
    but it usually reaches the goal after a fraction of the cells.
    """
    blocked = occupancy_grid(
        scenario.obstacles, scenario.robot.footprint_radius, width, height, resolution
    )
    ny, nx = blocked.shape

    def cell(x: float, y: float) -> tuple[int, int]:
        i = min(ny - 1, max(0, int(y / height * ny)))
        j = min(nx - 1, max(0, int(x / width * nx)))
        return i, j

    start = cell(scenario.start.x, scenario.start.y)
    gi, gj = cell(scenario.goal.x, scenario.goal.y)
    if blocked[start] or blocked[gi, gj]:
        return False
    free = (~blocked).ravel().tolist()
    seen = [False] * (nx * ny)
    target = gi * nx + gj
    first = start[0] * nx + start[1]
    seen[first] = True
    frontier = [(abs(start[0] - gi) + abs(start[1] - gj), first)]
    while frontier:
        _, k = heapq.heappop(frontier)
        if k == target:
            return True
        i, j = divmod(k, nx)
        for a, b in ((i + 1, j), (i - 1, j), (i, j + 1), (i, j - 1)):
            if 0 <= a < ny and 0 <= b < nx:
                m = a * nx + b
                if free[m] and not seen[m]:
                    seen[m] = True
                    heapq.heappush(frontier, (abs(a - gi) + abs(b - gj), m))
    return False


def _draw_obstacles(
    cfg: SceneConfig, rng: np.random.Generator, start: Pose, goal: Goal, robot: RobotSpec
) -> list[Obstacle] | None:
    count = int(rng.integers(cfg.min_obstacles, cfg.max_obstacles + 1))
    placed: list[Obstacle] = []
    for _ in range(count):
        for _try in range(100):
            radius = float(rng.uniform(cfg.min_radius, cfg.max_radius))
            cx = float(rng.uniform(radius, cfg.width - radius))
            cy = float(rng.uniform(radius, cfg.height - radius))
            ends = (start.x, start.y), (goal.x, goal.y)
            keep = radius + robot.footprint_radius + cfg.endpoint_clearance
            if any(math.dist((cx, cy), p) < keep for p in ends):
                continue
            if any(math.dist((cx, cy), o.centre) < radius + o.radius + cfg.min_gap for o in placed):
                continue
            velocity = (0.0, 0.0)
            if cfg.max_speed > 0 and rng.uniform() < cfg.moving_fraction:
                speed = float(rng.uniform(0.0, cfg.max_speed))
                angle = float(rng.uniform(-math.pi, math.pi))
                velocity = (speed * math.cos(angle), speed * math.sin(angle))
            placed.append(Obstacle(centre=(cx, cy), radius=radius, velocity=velocity))
            break
        else:
            return None
    return placed


def generate_scene(
    cfg: SceneConfig, rng: np.random.Generator, name: str, robot: RobotSpec | None = None
) -> Scenario:
    """One random scene with a collision-free path (see the module docstring).

    Parameters
    ----------
    cfg
        Scene settings.
    rng
        Source of randomness; the scene is a pure function of its state.
    name
        The scenario's name.
    robot
        Robot spec (the default diffbot when None).

    Raises
    ------
    SceneGenerationError
        No valid scene within ``cfg.max_attempts`` draws.
    """
    robot = robot or RobotSpec()
    margin = robot.footprint_radius + 0.05
    for _attempt in range(cfg.max_attempts):
        start = Pose(
            x=float(rng.uniform(margin, cfg.edge_band)),
            y=float(rng.uniform(margin, cfg.height - margin)),
            theta=float(rng.uniform(-math.pi, math.pi)),
        )
        goal = Goal(
            x=float(rng.uniform(cfg.width - cfg.edge_band, cfg.width - margin)),
            y=float(rng.uniform(margin, cfg.height - margin)),
        )
        obstacles = _draw_obstacles(cfg, rng, start, goal, robot)
        if obstacles is None:
            continue
        moving = sum(o.moving for o in obstacles)
        scenario = Scenario(
            name=name,
            problem="random",
            description=f"{len(obstacles)} obstacles ({moving} moving)",
            start=start,
            goal=goal,
            obstacles=tuple(obstacles),
            robot=robot,
            simulation=SimulationParams(time_limit=cfg.time_limit),
        )
        if path_exists(scenario, cfg.width, cfg.height, cfg.grid_resolution):
            return scenario
    raise SceneGenerationError(
        f"no valid scene after {cfg.max_attempts} draws; loosen the scene settings "
        "(fewer or smaller obstacles, a smaller gap or clearance)"
    )


def generate_scenes(cfg: SceneConfig, count: int, seed: int) -> list[Scenario]:
    """``count`` scenes named ``random-s{seed}-{k:05d}``; scene k uses child k of the seed."""
    children = np.random.SeedSequence(seed).spawn(count)
    return [
        generate_scene(cfg, np.random.default_rng(child), f"random-s{seed}-{k:05d}")
        for k, child in enumerate(children)
    ]
