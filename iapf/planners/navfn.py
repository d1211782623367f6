"""``navigation-function``: Rimon and Koditschek's navigation function for sphere worlds
(1992), followed with the paper's polar law.

A sphere world is a disc workspace containing disjoint disc obstacles. With the
robot reduced to its centre (each obstacle grown by the footprint and a margin),

    φ(q) = γ(q) / (γ(q)^κ + β(q))^(1/κ),   γ = ||q - q_goal||²,
    β = β_0 Π β_i,   β_0 = R_0² - ||q - q_0||²,   β_i = ||q - c_i||² - R_i²,

is a navigation function for κ large enough: its only minimum in the free space is
the goal. Its negative gradient is, up to a positive factor,

    -∇φ ∝ (γ/κ) Σ_i ∇β_i / β_i - ∇γ,

which this planner hands to the polar law (Eq. 11-14); that form never overflows.

The scene gives no workspace boundary, so the planner takes the disc centred on the
bounding box of start, goal and obstacles, reaching ``boundary_margin`` past the
farthest of them. The factory refuses scenes that are not sphere worlds (moving
obstacles, inflated obstacles that overlap). κ is the smallest of
:data:`KAPPA_LADDER` whose φ, sampled on a grid of the free space, has no minimum
but the goal ("free of spurious minima in practice"; the bound of the 1992 proof is
far larger and flattens φ to nothing near the obstacles; the ladder starts at the
smallest κ that worked on the tuning scenes).
"""

from __future__ import annotations

import math
from typing import Any, ClassVar

import numpy as np
from numpy.typing import NDArray
from pydantic.dataclasses import dataclass as pdataclass

from iapf.core.declare import Offers, PlannerContext, PlannerDeclaration
from iapf.core.errors import IapfError
from iapf.core.params import STRICT, param
from iapf.core.planning import ObstacleView, Output

#: κ tried in turn. Below 16 the ideal robot stalls on slopes the grid check does not
#: flag as minima (static random scenes, seed 1100, 40 scenes, kinematic plant:
#: κ = 4 reaches 23, κ = 8 reaches 28, κ = 16 and κ = 32 reach all 40).
KAPPA_LADDER = (16.0, 24.0, 32.0, 48.0, 64.0)


#: The spurious-minimum check samples at most this many points per side (large scenes
#: get a coarser grid; 400² points x K obstacles stays within seconds up to K ~ 2,000).
MAX_CHECK_CELLS = 400


class NotASphereWorldError(IapfError):
    """The scene is not a sphere world, so the navigation function does not apply."""


@pdataclass(frozen=True, config=STRICT)
class NavfnParams:
    """Parameters of ``navigation-function``."""

    safety: float = param(0.05, "m", "Margin added to footprint + obstacle radius", ge=0)
    boundary_margin: float = param(1.5, "m", "Workspace disc reaches this past the scene", gt=0)
    check_step: float = param(0.05, "m", "Grid step of the spurious-minimum check", gt=0)
    swirl: float = param(
        0.1, "1", "Tie-break: tangent of the angle the obstacles' push is turned by", ge=0
    )


@pdataclass(frozen=True, config=STRICT)
class SphereWorld:
    """A disc workspace ``(centre, radius)`` with disjoint disc obstacles, in metres."""

    centre: tuple[float, float]
    radius: float
    obstacles: tuple[tuple[float, float], ...]
    radii: tuple[float, ...]
    goal: tuple[float, float]


def log_phi(world: SphereWorld, kappa: float, x: NDArray[Any], y: NDArray[Any]) -> NDArray[Any]:
    """``log φ`` at points (x, y) [m] (any shape); ``-inf`` at the goal, nan outside."""
    gamma = (x - world.goal[0]) ** 2 + (y - world.goal[1]) ** 2
    with np.errstate(divide="ignore", invalid="ignore"):
        return _log_phi(world, kappa, x, y, gamma)


def _log_phi(
    world: SphereWorld, kappa: float, x: NDArray[Any], y: NDArray[Any], gamma: NDArray[Any]
) -> NDArray[Any]:
    log_beta = np.log(world.radius**2 - (x - world.centre[0]) ** 2 - (y - world.centre[1]) ** 2)
    for (cx, cy), r in zip(world.obstacles, world.radii, strict=True):
        log_beta = log_beta + np.log((x - cx) ** 2 + (y - cy) ** 2 - r * r)
    log_gamma = np.log(gamma)
    return np.asarray(log_gamma - np.logaddexp(kappa * log_gamma, log_beta) / kappa)


def spurious_minima(world: SphereWorld, kappa: float, step: float) -> int:
    """Grid points of the free space, away from the goal, lower than all 8 neighbours."""
    n = min(max(8, math.ceil(2.0 * world.radius / step)), MAX_CHECK_CELLS)
    xs = np.linspace(world.centre[0] - world.radius, world.centre[0] + world.radius, n)
    ys = np.linspace(world.centre[1] - world.radius, world.centre[1] + world.radius, n)
    gx, gy = np.meshgrid(xs, ys)
    f = log_phi(world, kappa, gx, gy)
    f = np.where(np.isfinite(f), f, np.inf)  # outside the free space: never a minimum
    core = f[1:-1, 1:-1]
    lower = np.ones_like(core, dtype=bool)
    for dy in (-1, 0, 1):
        for dx in (-1, 0, 1):
            if dx or dy:
                lower &= core < f[1 + dy : n - 1 + dy, 1 + dx : n - 1 + dx]
    near_goal = np.hypot(gx - world.goal[0], gy - world.goal[1])[1:-1, 1:-1] <= 2.0 * step
    return int(np.count_nonzero(lower & np.isfinite(core) & ~near_goal))


class NavigationFunctionPlanner:
    """Follows ``-∇φ`` of a sphere world with the polar law."""

    name = "navigation-function"
    output: ClassVar[Output] = "force"

    def __init__(self, world: SphereWorld, kappa: float, swirl: float) -> None:
        self.world = world
        self.kappa = kappa
        self.swirl = swirl

    def force(
        self, x: float, y: float, goal: tuple[float, float], obstacles: ObstacleView
    ) -> tuple[float, float]:
        """Direction of ``-∇φ`` at (x, y) (a positive multiple of it)."""
        w = self.world
        gdx, gdy = x - goal[0], y - goal[1]
        gamma = gdx * gdx + gdy * gdy
        bx, by = x - w.centre[0], y - w.centre[1]
        b0 = max(w.radius**2 - bx * bx - by * by, 1e-9)
        sx, sy = -2.0 * bx / b0, -2.0 * by / b0  # Σ ∇β_i/β_i, starting with the boundary
        ox = oy = 0.0
        for (cx, cy), r in zip(obstacles.centres, w.radii, strict=True):
            dx, dy = x - cx, y - cy
            bi = max(dx * dx + dy * dy - r * r, 1e-9)
            ox += 2.0 * dx / bi
            oy += 2.0 * dy / bi
        # Tie-break: φ's saddles (one per obstacle) attract along a symmetry line, where
        # the ideal robot would stop; the obstacles' push turned by a small fixed angle
        # (clockwise round each obstacle) moves it off the line and changes little else.
        e = self.swirl
        sx += ox + e * oy
        sy += oy - e * ox
        k = gamma / self.kappa
        return k * sx - 2.0 * gdx, k * sy - 2.0 * gdy


def sphere_world(context: PlannerContext[NavfnParams]) -> SphereWorld:
    """The run's scene as a sphere world, or :class:`NotASphereWorldError` saying why not."""
    name, params = context.scene, context.params
    if context.moving:
        raise NotASphereWorldError(
            f"navigation-function needs a static sphere world; {name} has moving obstacles"
        )
    grow = context.robot.footprint_radius + params.safety
    centres = tuple((float(x), float(y)) for x, y in context.obstacles.centres)
    radii = tuple(float(r) + grow for r in context.obstacles.radii)
    for j in range(len(centres)):
        for i in range(j):
            if math.dist(centres[i], centres[j]) <= radii[i] + radii[j]:
                raise NotASphereWorldError(
                    f"navigation-function needs disjoint obstacles; in {name} obstacles[{i}] and"
                    f" [{j}], grown by the robot's footprint, overlap"
                )
    start = context.start[:2]
    goal = context.goal
    for label, p in (("start", start), ("goal", goal)):
        for i, (c, r) in enumerate(zip(centres, radii, strict=True)):
            if math.dist(p, c) <= r:
                raise NotASphereWorldError(
                    f"navigation-function: the {label} of {name} is within obstacles[{i}] "
                    f"grown by the footprint and a {params.safety:g} m margin"
                )
    xs = [start[0], goal[0], *(c[0] - r for c, r in zip(centres, radii, strict=True))]
    xs += [c[0] + r for c, r in zip(centres, radii, strict=True)]
    ys = [start[1], goal[1], *(c[1] - r for c, r in zip(centres, radii, strict=True))]
    ys += [c[1] + r for c, r in zip(centres, radii, strict=True)]
    centre = (0.5 * (min(xs) + max(xs)), 0.5 * (min(ys) + max(ys)))
    reach = math.hypot(max(xs) - min(xs), max(ys) - min(ys)) / 2.0
    return SphereWorld(centre, reach + params.boundary_margin, centres, radii, goal)


def choose_kappa(world: SphereWorld, step: float) -> float:
    """The smallest κ of :data:`KAPPA_LADDER` with no spurious minimum on the grid."""
    for kappa in KAPPA_LADDER:
        if spurious_minima(world, kappa, step) == 0:
            return kappa
    return KAPPA_LADDER[-1]


def make(context: PlannerContext[NavfnParams]) -> NavigationFunctionPlanner:
    """Factory: refuses scenes that are not sphere worlds (:class:`NotASphereWorldError`)."""
    params = context.params
    world = sphere_world(context)
    return NavigationFunctionPlanner(world, choose_kappa(world, params.check_step), params.swirl)


NAVIGATION_FUNCTION: PlannerDeclaration[NavfnParams] = PlannerDeclaration(
    "navigation-function",
    make,
    NavfnParams,
    "force",
    Offers(sizes=True, needs_map=True),
    "Rimon and Koditschek's navigation function, in static sphere worlds only.",
)
