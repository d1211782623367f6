"""``physics_loop_vs_raw_step`` for the MuJoCo plant (see :mod:`iapf.physics.throughput`).

The closed loop runs one scenario on a :class:`MujocoPlant`; the raw rate is that of
bare ``mj_step`` calls in the same world rebuilt from the same scenario, replaying the
run's wheel torques: each run of steps under one torque is one ``mj_step`` call with
``nstep``, as the plant makes it. Only the ``mj_step`` calls are timed in the replay
(:func:`iapf.drive.loop_bench.time_replay`).
"""

from __future__ import annotations

import itertools

from iapf.drive.loop_bench import bench_loop, time_replay
from iapf.drive.timing import PhysicsLoopBench
from iapf.physics_mujoco.plant import MujocoPlant
from iapf.world.scenario import Scenario


def raw_seconds(
    plant: MujocoPlant, scenario: Scenario, torques: list[tuple[float, float]]
) -> tuple[float, float, float]:
    """CPU and wall seconds in bare ``mj_step``, replaying ``torques`` in a fresh world."""
    plant.reset(scenario)
    runs = [(pair, sum(1 for _ in group)) for pair, group in itertools.groupby(torques)]
    return time_replay(runs, plant.apply_torques, plant.raw_step)


def measure_mujoco_loop(
    scenario: Scenario, planner: str = "iapf", repeats: int = 3
) -> PhysicsLoopBench:
    """Run ``planner`` on ``scenario`` in MuJoCo, then time bare steps of that world.

    The fastest of ``repeats`` loop and replay runs count, as for the bullet plant.
    """
    with MujocoPlant() as plant:
        return bench_loop(plant, scenario, planner, repeats, raw_seconds)
