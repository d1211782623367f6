"""Many ideal robots stepped together, vectorized over the batch (Monte Carlo use).

Each run ends by the single-robot loop's own rules (:mod:`iapf.sim.termination`,
evaluated on arrays): a batch of N copies gives each robot the reason, the step and
the pose that N runs of :func:`iapf.sim.loop.simulate` on the kinematic plant give.
The planner's field is the same code as the single-robot loop, evaluated with
:data:`iapf.core.numerics.ARRAY` ops on arrays of shape (N,) (``Planner.force_array``).
The command path is the single robot's too, on arrays: the polar law
(:func:`iapf.core.control.polar_law`, Eq. 11-14), the command limits
(:class:`iapf.sim.limits.CommandLimits`) and the exact unicycle step
(:func:`iapf.core.kinematics.unicycle_step`, Eq. 10), each written once on the
:mod:`iapf.core.numerics` ops, whose array and float operations give the same floats.
``tests/test_montecarlo.py`` checks a batch against the single-robot loop, including
copies that collide and copies that stall.
"""

from __future__ import annotations

import itertools
from concurrent.futures import Executor
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from iapf.core.control import polar_law
from iapf.core.kinematics import unicycle_step
from iapf.core.numerics import ARRAY
from iapf.core.planners import IapfPlanner, TapfPlanner
from iapf.sim.limits import CommandLimits
from iapf.sim.termination import (
    ORDER,
    RUNNING,
    Limits,
    Reason,
    StuckWatch,
    finite_pose,
    reason_code,
)
from iapf.world.scenario import Scenario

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

    def chunk(self, lo: int, hi: int) -> PerturbedScenes:
        """Copies ``lo`` to ``hi - 1``."""
        return PerturbedScenes(
            self.start[lo:hi], self.goal[lo:hi], self.centres[lo:hi], self.velocity
        )


def perturb(
    scenario: Scenario, n: int, rng: np.random.Generator, sigma: float = 0.1
) -> PerturbedScenes:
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
    """How and where each robot of a batch ended.

    Attributes
    ----------
    pose
        Poses (x, y, θ) when each run ended [m, m, rad], shape (N,3).
    codes
        Termination codes (:data:`iapf.sim.termination.ORDER` index, or
        :data:`~iapf.sim.termination.RUNNING` for a robot still going when the step
        cap was hit), shape (N,).
    steps
        Control steps each robot took, shape (N,).
    """

    pose: Array
    codes: NDArray[np.int64]
    steps: NDArray[np.int64]

    @property
    def reasons(self) -> list[Reason | None]:
        """Why each run ended, as the single-robot loop says it (None: still running)."""
        return [None if c == RUNNING else ORDER[c] for c in self.codes.tolist()]

    @property
    def reached(self) -> NDArray[np.bool_]:
        """The goal was reached, shape (N,)."""
        reached: NDArray[np.bool_] = self.codes == ORDER.index(Reason.REACHED)
        return reached

    @property
    def robot_steps(self) -> int:
        """Control steps taken by all the robots together."""
        return int(self.steps.sum())


@dataclass
class _Running:
    """The robots of a chunk still running, compacted as runs end.

    ``index`` maps each to its place in the chunk, shape (n,); ``centres`` holds the
    obstacle centres at t = 0 as (K, 2, n), so each obstacle's x and y are contiguous.
    """

    index: NDArray[np.int64]
    x: Array
    y: Array
    theta: Array
    gx: Array
    gy: Array
    centres: Array
    v: Array  # the last command applied [m/s], [rad/s] (the limits' memory)
    w: Array

    def keep(self, mask: NDArray[np.bool_]) -> _Running:
        return _Running(
            self.index[mask],
            self.x[mask],
            self.y[mask],
            self.theta[mask],
            self.gx[mask],
            self.gy[mask],
            self.centres[:, :, mask],
            self.v[mask],
            self.w[mask],
        )


def _start(scenes: PerturbedScenes) -> _Running:
    return _Running(
        np.arange(scenes.size),
        scenes.start[:, 0].copy(),
        scenes.start[:, 1].copy(),
        scenes.start[:, 2].copy(),
        scenes.goal[:, 0].copy(),
        scenes.goal[:, 1].copy(),
        np.ascontiguousarray(scenes.centres.transpose(1, 2, 0)),
        np.zeros(scenes.size),
        np.zeros(scenes.size),
    )


def _run_chunk(
    scenes: PerturbedScenes,
    planner: TapfPlanner | IapfPlanner,
    scenario: Scenario,
    max_steps: int | None,
) -> tuple[Array, NDArray[np.int64], NDArray[np.int64]]:
    """Step one chunk until every run has ended (or ``max_steps``): pose, codes, steps."""
    limits = Limits.of(scenario)
    ctrl = scenario.controller
    bounds = CommandLimits(scenario.robot)
    velocity = scenes.velocity[:, :, None]  # (K, 2, 1)
    radii = np.array([o.radius for o in scenario.obstacles], dtype=float)
    # Contact distance per obstacle, as the kinematic plant's (footprint + radius) [m].
    reach = (radii + scenario.robot.footprint_radius)[:, None]
    box = scenario.robot.footprint  # a box outline is tested with its own gap
    pose = scenes.start.copy()
    codes = np.full(scenes.size, RUNNING, dtype=np.int64)
    steps = np.zeros(scenes.size, dtype=np.int64)
    robots = _start(scenes)
    watch = StuckWatch(limits, ARRAY, scenes.size)
    t = 0.0
    step = 0
    while robots.index.size:
        # The motion model of iapf.world.motion (centre + velocity t) on every copy at once.
        at = robots.centres + velocity * t
        rho = np.hypot(robots.gx - robots.x, robots.gy - robots.y)
        if box.is_box:
            gaps = box.gaps(robots.x, robots.y, robots.theta, np.moveaxis(at, 2, 0), radii)
            contact = np.any(gaps < 0.0, axis=1)
        else:
            contact = np.any(np.hypot(robots.x - at[:, 0], robots.y - at[:, 1]) < reach, axis=0)
        finite = finite_pose(robots.x, robots.y, robots.theta)
        code = reason_code(False, finite, contact, rho, t, limits, watch, ARRAY)
        ended = code != RUNNING
        if max_steps is not None and step >= max_steps:
            ended = np.ones_like(ended)  # the cap: the rest stay RUNNING
        if ended.any():
            done = robots.index[ended]
            codes[done] = code[ended]
            steps[done] = step
            pose[done] = np.stack([robots.x[ended], robots.y[ended], robots.theta[ended]], -1)
            going = ~ended
            robots, at, rho = robots.keep(going), at[:, :, going], rho[going]
            watch.keep(going)
        if not robots.index.size:
            break
        obstacles = [(at[j, 0], at[j, 1]) for j in range(at.shape[0])]
        fx, fy = planner.force_array(robots.x, robots.y, (robots.gx, robots.gy), obstacles)
        goal = (robots.gx, robots.gy)
        v, omega = polar_law(robots.x, robots.y, robots.theta, fx, fy, goal, ctrl, ARRAY)
        # The robot's limits, as every plant applies them, from each robot's last command.
        v, omega = bounds.apply(v, omega, robots.v, robots.w, limits.dt, ARRAY)
        robots.v, robots.w = v, omega
        robots.x, robots.y, robots.theta = unicycle_step(
            robots.x, robots.y, robots.theta, v, omega, limits.dt, ARRAY
        )
        # Summed step by step as the plant sums it, so the times are the same floats.
        t += limits.dt
        step += 1
    return pose, codes, steps


def run_batch(
    scenes: PerturbedScenes,
    planner: TapfPlanner | IapfPlanner,
    scenario: Scenario,
    max_steps: int | None = None,
    executor: Executor | None = None,
    chunks: int = 1,
) -> BatchOutcome:
    """Run every copy until its run ends, as :func:`iapf.sim.loop.simulate` would.

    Each robot is checked every control period (``scenario.simulation.dt``) by the
    loop's own rules (:mod:`iapf.sim.termination`: fault or non-finite pose, contact
    with an obstacle, goal reached, stuck, time limit, in that order) and leaves the
    batch when one holds, with the same reason, at the same step, as a single run of
    that copy on the kinematic plant. ``max_steps`` caps the steps (robots still
    going then stay RUNNING); without it the time limit ends every run.

    With an ``executor`` (a process pool, say) the batch is split into ``chunks``
    parts run side by side; robots are independent, so the result is the same for
    any split. Threads do not help here: at a few thousand robots a NumPy call is
    too short to amortize the hand-over of the GIL.
    """
    n = scenes.size
    parts_count = max(1, chunks) if executor is not None else 1
    bounds = np.linspace(0, n, parts_count + 1).astype(int)
    parts = [scenes.chunk(lo, hi) for lo, hi in itertools.pairwise(bounds)]
    if executor is None:
        results = [_run_chunk(parts[0], planner, scenario, max_steps)]
    else:
        futures = [
            executor.submit(_run_chunk, part, planner, scenario, max_steps) for part in parts
        ]
        results = [f.result() for f in futures]
    pose, codes, steps = (np.concatenate([r[k] for r in results]) for k in range(3))
    return BatchOutcome(pose, codes, steps)
