"""Many ideal robots stepped together, vectorized over the batch (Monte Carlo use).

The same planner, controller and unicycle code as the single-robot loop, evaluated
with :data:`iapf.numerics.ARRAY` ops on arrays of shape (N,): one NumPy call per
formula for the whole batch instead of one Python loop per robot.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from iapf.control import polar_law
from iapf.kinematics import unicycle_step
from iapf.numerics import ARRAY
from iapf.planners import IapfPlanner, TapfPlanner
from iapf.scenario import Scenario

Array = NDArray[np.float64]


@dataclass(frozen=True)
class PerturbedScenes:
    """N copies of one scenario with perturbed start, goal and obstacle centres.

    Attributes
    ----------
    start
        Start poses (x, y, θ) [m, m, rad], shape (N, 3).
    goal
        Goals [m], shape (N, 2).
    centres
        Obstacle centres at t = 0 [m], shape (N, K, 2).
    velocity
        Obstacle velocities [m/s], shape (K, 2) (shared).
    """

    start: Array
    goal: Array
    centres: Array
    velocity: Array

    @property
    def size(self) -> int:
        """Number of copies N."""
        return int(self.start.shape[0])


def perturb(scenario: Scenario, n: int, rng: np.random.Generator, sigma: float = 0.1) -> PerturbedScenes:
    """N copies of ``scenario`` with Gaussian noise of ``sigma`` [m] on every position."""
    start = np.tile([scenario.start.x, scenario.start.y, scenario.start.theta], (n, 1))
    start[:, :2] += rng.normal(0.0, sigma, (n, 2))
    goal = np.tile([scenario.goal.x, scenario.goal.y], (n, 1)) + rng.normal(0.0, sigma, (n, 2))
    base = np.array([o.centre for o in scenario.obstacles], dtype=float).reshape(-1, 2)
    centres = base[None, :, :] + rng.normal(0.0, sigma, (n, *base.shape))
    velocity = np.array([o.velocity for o in scenario.obstacles], dtype=float).reshape(-1, 2)
    return PerturbedScenes(start, goal, centres, velocity)


@dataclass(frozen=True)
class BatchOutcome:
    """Where each robot of a batch ended.

    Attributes
    ----------
    pose
        Final poses (x, y, θ), shape (N, 3).
    reached
        Goal reached within the controller's tolerance, shape (N,).
    steps
        Control steps taken by the batch (all robots stepped together).
    """

    pose: Array
    reached: NDArray[np.bool_]
    steps: int


def run_batch(
    scenes: PerturbedScenes,
    planner: TapfPlanner | IapfPlanner,
    scenario: Scenario,
    steps: int,
) -> BatchOutcome:
    """Step every copy for ``steps`` control periods (``scenario.simulation.dt`` each).

    Robots inside the goal tolerance receive a zero command from the polar law, so
    they stay put while the rest go on.
    """
    dt = scenario.simulation.dt
    ctrl = scenario.controller
    x, y, theta = (scenes.start[:, i].copy() for i in range(3))
    goal = (scenes.goal[:, 0], scenes.goal[:, 1])
    k = scenes.centres.shape[1]
    for step in range(steps):
        t = step * dt
        obstacles = [
            (scenes.centres[:, j, 0] + scenes.velocity[j, 0] * t,
             scenes.centres[:, j, 1] + scenes.velocity[j, 1] * t)
            for j in range(k)
        ]
        term = planner.term((x, y), goal, obstacles, ARRAY)
        v, omega = polar_law(x, y, theta, -term.dx, -term.dy, goal, ctrl, ARRAY)
        x, y, theta = unicycle_step(x, y, theta, v, omega, dt, ARRAY)
    rho = np.hypot(goal[0] - x, goal[1] - y)
    return BatchOutcome(np.stack([x, y, theta], -1), rho <= ctrl.goal_tolerance, steps)
