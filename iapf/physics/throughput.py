"""How much the closed loop costs on top of bare physics: ``physics_loop_vs_raw_step``.

The closed loop (planner, controller, mapper, motors, obstacle motion, pose, contact
and fault read-back) runs one scenario on a :class:`BulletPlant`; its rate is the
physics steps it took divided by the run's wall time. The raw rate is that of bare
``stepSimulation`` calls in the same world, rebuilt from the same scenario in the
same client and process, replaying the run's wheel torques, physics step by physics
step, so the robot meets the same contacts. Only the ``stepSimulation`` calls are
timed in the replay (the torques are set between timed calls; the clocks' own cost is
subtracted, :func:`iapf.drive.loop_bench.time_replay`), so the ratio is the
share of the closed loop's wall time that is physics: the loop's cost includes the
wheel drivers' per-step work. 1.0 would mean the loop adds nothing.
"""

from __future__ import annotations

import pybullet as p

from iapf.drive.loop_bench import bench_loop, time_replay
from iapf.drive.timing import PhysicsLoopBench
from iapf.physics.bullet_plant import BulletPlant
from iapf.world.scenario import Scenario


def raw_seconds(
    plant: BulletPlant, scenario: Scenario, torques: list[tuple[float, float]]
) -> tuple[float, float, float]:
    """CPU and wall seconds in bare ``stepSimulation``, replaying ``torques`` in a fresh world."""
    plant.reset(scenario)
    client, step = plant.world.client, p.stepSimulation

    def bare_step(_: int) -> None:
        step(physicsClientId=client)

    # Bullet clears the torques after every call: one call per logged pair.
    return time_replay([(pair, 1) for pair in torques], plant.apply_torques, bare_step)


def measure_physics_loop(
    scenario: Scenario, planner: str = "iapf", repeats: int = 3
) -> PhysicsLoopBench:
    """Run ``planner`` on ``scenario`` under physics, then time bare steps of that world.

    Loop and replay alternate ``repeats`` times and the fastest of each counts: the
    minimum is the best estimate of the undisturbed cost, and taking it on both
    sides keeps the ratio fair.

    Parameters
    ----------
    scenario
        The world and run settings.
    planner
        A registered planner name (:func:`iapf.sim.registry.planner_names`).
    repeats
        Number of loop + replay pairs (at least 1).
    """
    with BulletPlant() as plant:
        return bench_loop(plant, scenario, planner, repeats, raw_seconds)


def physics_loop_vs_raw_step(scenario: Scenario, planner: str = "iapf", repeats: int = 3) -> float:
    """The bench key ``physics_loop_vs_raw_step`` (target ≥ 0.85); see the module doc."""
    return measure_physics_loop(scenario, planner, repeats).ratio
