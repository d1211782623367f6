"""Throughput of the planner and the ideal loop behind ``iapf bench``.

Each figure is measured in this process; ratios compare against a baseline run in
the same process, so a busy machine skews both sides alike.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from concurrent.futures import Executor, ProcessPoolExecutor
from multiprocessing import get_context
from typing import Any

import numpy as np

from iapf.core.planners import IapfPlanner
from iapf.sim.batched import perturb, run_batch
from iapf.sim.loop import simulate
from iapf.sim.plant import KinematicPlant
from iapf.sim.registry import make_planner
from iapf.world.scenario import Goal, Obstacle, Pose, Scenario, resolve_scenario


def _best_of(repeats: int, fn: Callable[[], float]) -> float:
    """The best (highest) rate of ``repeats`` measurements: the least disturbed one."""
    return max(fn() for _ in range(repeats))


def kinematic_steps_per_s(scenario: str = "EN3", repeats: int = 3) -> float:
    """Control steps per second of one IAPF run on the ideal plant, planner and
    controller included (the whole :func:`iapf.sim.loop.simulate` loop)."""
    sc = resolve_scenario(scenario)

    def once() -> float:
        result = simulate(sc, "iapf", KinematicPlant())
        return result.metrics.steps / result.wall_time_s

    return _best_of(repeats, once)


def batched_robot_steps_per_s(
    n: int = 10_000,
    steps: int = 100,
    scenario: str = "EN3",
    seed: int = 0,
    repeats: int = 3,
    processes: int = 1,
) -> float:
    """Robot-steps per second of IAPF on ``n`` perturbed copies of ``scenario``
    stepped together for up to ``steps`` control periods
    (:func:`iapf.sim.batched.run_batch`, termination checks included; a robot whose
    run ends leaves the batch, and only the steps taken count).

    With ``processes > 1`` the batch is split over that many worker processes of a
    pool started (and warmed up) before the clock starts, as a Monte Carlo session
    would keep one; the figure is the stepping throughput.
    """
    sc = resolve_scenario(scenario)
    planner = IapfPlanner(sc.planners.iapf)  # the batch needs the field, not the contract
    scenes = perturb(sc, n, np.random.default_rng(seed))

    def measure(pool: Executor | None) -> float:
        def once() -> float:
            started = time.perf_counter()
            outcome = run_batch(scenes, planner, sc, steps, pool, processes)
            return outcome.robot_steps / (time.perf_counter() - started)

        return _best_of(repeats, once)

    if processes <= 1:
        return measure(None)
    with ProcessPoolExecutor(processes, mp_context=get_context("spawn")) as pool:
        run_batch(scenes.chunk(0, processes), planner, sc, 1, pool, processes)  # warm-up
        return measure(pool)


#: Obstacle counts of the planner-cost figures (``iapf bench``).
FORCE_COUNTS = (2, 32, 128, 512, 2048)


def crowd_scenario(count: int, seed: int = 0) -> Scenario:
    """``count`` posts (radius 0.3 m) on a jittered grid, one per ~6 m², start and goal
    at opposite corners: a sphere world every planner accepts, for cost figures."""
    rng = np.random.default_rng(seed)
    side = max(1, math.ceil(math.sqrt(count)))
    spacing = math.sqrt(6.0)
    cells = [(i, j) for i in range(side) for j in range(side)][:count]
    obstacles = [
        Obstacle(
            centre=(
                (i + 1.0) * spacing + float(rng.uniform(-0.4, 0.4)),
                (j + 1.0) * spacing + float(rng.uniform(-0.4, 0.4)),
            ),
            radius=0.3,
        )
        for i, j in cells
    ]
    far = (side + 1.0) * spacing
    return Scenario(
        name=f"crowd-{count}",
        start=Pose(x=0.0, y=0.0),
        goal=Goal(x=far, y=far),
        obstacles=tuple(obstacles),
    )


def planner_evals_per_s(planner: str, count: int, seconds: float = 0.3) -> float:
    """Planner evaluations (one force, or one command) per second with ``count``
    obstacles (:func:`crowd_scenario`), at fixed points spread over the scene; the
    obstacles stand still, as in a static scene's run. At least one evaluation."""
    from iapf.core.planning import ObstacleView
    from iapf.core.planning import Pose as PlannerPose

    sc = crowd_scenario(count)
    built: Any = make_planner(planner, sc)
    centres = [o.centre for o in sc.obstacles]
    view = ObstacleView(
        tuple(centres), tuple(o.radius for o in sc.obstacles), ((0.0, 0.0),) * count
    )
    goal = (sc.goal.x, sc.goal.y)
    pts = np.random.default_rng(1).uniform(0.0, goal[0], (64, 2)).tolist()
    output = built.output

    def one(x: float, y: float) -> None:
        if output == "force":
            built.force(x, y, goal, view)
        else:
            # A new instant each call, so planners that hold a command replan every time.
            built.command(PlannerPose(x, y, 0.0, t=float(done)), goal, view)

    done = 0
    started = time.perf_counter()
    while done == 0 or time.perf_counter() - started < seconds:
        x, y = pts[done % len(pts)]
        one(x, y)
        done += 1
    return done / (time.perf_counter() - started)
