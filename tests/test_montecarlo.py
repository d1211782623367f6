"""The batched Monte Carlo stepping agrees with the single-robot loop."""

from __future__ import annotations

from concurrent.futures import ProcessPoolExecutor
from multiprocessing import get_context

import numpy as np
import pytest

from iapf.sim.batched import PerturbedScenes, perturb, run_batch
from iapf.sim.loop import Reason, simulate
from iapf.sim.plant import KinematicPlant
from iapf.sim.registry import make_planner
from iapf.world.scenario import (
    Goal,
    Obstacle,
    Pose,
    Scenario,
    resolve_scenario,
    scenario_from_mapping,
)


def _copy(scenario: Scenario, scenes: PerturbedScenes, i: int) -> Scenario:
    obstacles = tuple(
        Obstacle(centre=tuple(scenes.centres[i, j]), radius=o.radius, velocity=o.velocity)
        for j, o in enumerate(scenario.obstacles)
    )
    x, y, theta = scenes.start[i]
    return scenario.model_copy(
        update={
            # Unvalidated: a copy may carry a non-finite start, on purpose.
            "start": Pose.model_construct(x=x, y=y, theta=theta),
            "goal": Goal(x=scenes.goal[i, 0], y=scenes.goal[i, 1]),
            "obstacles": obstacles,
        }
    )


#: A scene where a fast obstacle comes head-on at the robot: perturbed copies collide,
#: reach the goal, or run out of time (30 s) behind a second obstacle.
CROSSING = {
    "name": "crossing",
    "start": {"x": 0.0, "y": 5.0},
    "goal": {"x": 10.0, "y": 5.0},
    "obstacles": [
        {"centre": [9.0, 5.0], "radius": 0.5, "velocity": [-1.5, 0.0]},
        {"centre": [7.5, 4.5], "radius": 0.6},
    ],
    "simulation": {"time_limit": 30.0},
}


def _compare_with_single_runs(
    scenario: Scenario, scenes: PerturbedScenes, planner: str
) -> list[Reason]:
    """Run the batch and each copy alone; assert they agree; return the single reasons.

    The batch runs the single robot's command path on arrays, so every copy ends for
    the same reason, at the same step, at the same pose to the last bit.
    """
    batch = run_batch(scenes, make_planner(planner, scenario), scenario)
    reasons = []
    for i in range(scenes.size):
        single = simulate(_copy(scenario, scenes, i), planner, KinematicPlant())
        end = [single.trajectory.x[-1], single.trajectory.y[-1], single.trajectory.theta[-1]]
        assert batch.reasons[i] is single.reason, i
        assert batch.steps[i] == single.metrics.steps, i
        np.testing.assert_array_equal(batch.pose[i], end, err_msg=str(i))  # bit for bit
        reasons.append(single.reason)
    return reasons


@pytest.mark.parametrize("planner", ["iapf", "tapf"])
def test_batch_ends_each_copy_as_a_single_run_would(planner: str) -> None:
    scenario = scenario_from_mapping(CROSSING)
    scenes = perturb(scenario, 16, np.random.default_rng(1), sigma=0.5)
    scenes.start[0, 0] = np.nan  # a robot whose state is not finite: a fault at once
    reasons = _compare_with_single_runs(scenario, scenes, planner)
    assert reasons[0] is Reason.FAULT
    # The copies cover the other endings too: the comparison above saw each of them.
    assert {Reason.COLLISION, Reason.REACHED} <= set(reasons)


def test_batch_says_stuck_where_single_runs_do() -> None:
    scenario = resolve_scenario("EN3")
    scenes = perturb(scenario, 12, np.random.default_rng(3), sigma=0.3)
    reasons = _compare_with_single_runs(scenario, scenes, "tapf")
    assert Reason.STUCK in reasons
    assert Reason.REACHED in reasons


def test_a_robot_that_drives_into_an_obstacle_is_not_counted_as_reached() -> None:
    scenario = scenario_from_mapping(CROSSING)
    scenes = perturb(scenario, 1, np.random.default_rng(0), sigma=0.0)
    scenes.centres[0, 0] = [5.0, 5.0]  # parked across the straight path, moving toward it
    outcome = run_batch(scenes, make_planner("tapf", scenario), scenario)
    assert outcome.reasons == [Reason.COLLISION]
    assert not outcome.reached[0]


def test_a_step_cap_leaves_the_unfinished_runs_running() -> None:
    scenario = resolve_scenario("EN1")
    scenes = perturb(scenario, 4, np.random.default_rng(2), sigma=0.05)
    outcome = run_batch(scenes, make_planner("iapf", scenario), scenario, max_steps=50)
    assert outcome.reasons == [None] * 4
    np.testing.assert_array_equal(outcome.steps, 50)
    assert outcome.robot_steps == 200


@pytest.mark.slow  # starts a process pool
def test_splitting_over_processes_does_not_change_results() -> None:
    scenario = resolve_scenario("EN3")
    scenes = perturb(scenario, 101, np.random.default_rng(5))
    planner = make_planner("iapf", scenario)
    one = run_batch(scenes, planner, scenario, 300)
    with ProcessPoolExecutor(2, mp_context=get_context("spawn")) as pool:
        three = run_batch(scenes, planner, scenario, 300, pool, chunks=3)
    np.testing.assert_array_equal(one.pose, three.pose)
    np.testing.assert_array_equal(one.codes, three.codes)
    np.testing.assert_array_equal(one.steps, three.steps)
