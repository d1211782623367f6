"""``iapf bench [--json]``: throughput figures of the planner, the batch and the physics."""

from __future__ import annotations

import argparse
import json
from collections.abc import Callable
from typing import Any

from iapf.bench import kinematic as bench


def _kinematic() -> float:
    return bench.kinematic_steps_per_s()


def _batched() -> float:
    return bench.batched_robot_steps_per_s(processes=2)


def _batched_one() -> float:
    return bench.batched_robot_steps_per_s(processes=1)


def _physics() -> float:
    from iapf.physics import physics_loop_vs_raw_step
    from iapf.world.scenario import resolve_scenario

    return float(physics_loop_vs_raw_step(resolve_scenario("EN3")))


def _mujoco() -> float:
    from iapf.physics_mujoco.throughput import measure_mujoco_loop
    from iapf.world.scenario import resolve_scenario

    return float(measure_mujoco_loop(resolve_scenario("EN3")).ratio)


def _pool() -> float:
    from iapf.bench.batch import process_pool_speedup

    return float(process_pool_speedup())


FIGURES: dict[str, Callable[[], float]] = {
    "kinematic_steps_per_s": _kinematic,
    "batched_robot_steps_per_s": _batched,
    "batched_robot_steps_per_s_1_process": _batched_one,
    "physics_loop_vs_raw_step": _physics,
    "mujoco_loop_vs_raw_step": _mujoco,
    "process_pool_speedup_2_workers": _pool,
}


def _barn_factor(plant: str) -> Callable[[], float]:
    def measure() -> float:
        from iapf.bench.barn import barn_real_time_factor

        return barn_real_time_factor(plant)

    return measure


def _barn_over_en3(plant: str) -> float:
    from iapf.bench.barn import barn_over_en3

    return barn_over_en3(plant)


def _barn_pass(worst: bool, plant: str = "bullet") -> float:
    from iapf.bench.barn import barn_pass_estimate

    estimate = barn_pass_estimate(plant, workers=2)
    return estimate.worst_minutes if worst else estimate.minutes


# BARN (iapf barn's default robot, the planner route-iapf): real-time factor of a run in
# world 0, and the minutes of a 300-world pass on 2 workers (iapf.bench.barn).
FIGURES.update(
    {
        "barn_bullet_real_time_factor": _barn_factor("bullet"),
        "barn_mujoco_real_time_factor": _barn_factor("mujoco"),
        "barn_bullet_real_time_factor_over_en3": lambda: _barn_over_en3("bullet"),
        "barn_mujoco_real_time_factor_over_en3": lambda: _barn_over_en3("mujoco"),
        "barn_300_worlds_bullet_2_workers_min": lambda: _barn_pass(worst=False),
        "barn_300_worlds_bullet_2_workers_worst_min": lambda: _barn_pass(worst=True),
        "barn_300_worlds_mujoco_2_workers_min": lambda: _barn_pass(False, "mujoco"),
    }
)


def _barn_lidar(over_truth: bool) -> float:
    from iapf.bench.barn import barn_lidar_over_truth, barn_lidar_real_time_factor

    return barn_lidar_over_truth() if over_truth else barn_lidar_real_time_factor()


# The same Bullet run under sensing: lidar, and its factor over the truth run's.
FIGURES.update(
    {
        "barn_bullet_lidar_real_time_factor": lambda: _barn_lidar(over_truth=False),
        "barn_bullet_lidar_over_truth": lambda: _barn_lidar(over_truth=True),
    }
)


def _planner_figure(planner: str, count: int) -> Callable[[], float]:
    return lambda: bench.planner_evals_per_s(planner, count)


def _planner_figures() -> dict[str, Callable[[], float]]:
    from iapf.sim.registry import planner_names

    return {
        f"planner_evals_per_s_{name}_{count}": _planner_figure(name, count)
        for name in planner_names()
        for count in bench.FORCE_COUNTS
    }


# Force (or command) evaluations per second of each planner at 2-2,048 obstacles.
FIGURES.update(_planner_figures())


def register(sub: Any) -> None:
    """Add the ``bench`` subcommand."""
    p: argparse.ArgumentParser = sub.add_parser("bench", help="measure throughput")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument(
        "--only", choices=sorted(FIGURES), action="append", help="measure only these figures"
    )
    p.set_defaults(func=_main)


def _main(args: argparse.Namespace) -> int:
    names = args.only or list(FIGURES)
    figures = {name: round(FIGURES[name](), 4) for name in names}
    if args.json:
        print(json.dumps(figures))
    else:
        for name, value in figures.items():
            print(f"{name:34s} {value:,.3f}")
    return 0
