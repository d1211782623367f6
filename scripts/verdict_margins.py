"""The figures the verdict's tolerances were chosen from: each pair's parts, measured.

For each scene, setting and engine it runs the planner on the kinematic plant and on
the engine and prints both outcomes, the times to goal and their difference, the
discrete Fréchet distance, the time-aligned RMS distance, the torque saturation and
the peak wheel slip, and the verdict (:func:`iapf.analysis.agreement.judge`, with the
tie probe of :mod:`iapf.analysis.ties` when ``--ties`` is given), with the side of the
start-goal line the physics run passed on most. Settings are envelope axes
(:func:`iapf.jobs.envelope_grid.vary`).

Usage::

    python scripts/verdict_margins.py iapf [payload_kg=40 a_max_mps2=10 ...]
        [--envs EN1,EN3] [--robot turtlebot3_burger] [--ties]
"""

from __future__ import annotations

import argparse
import functools

import numpy as np

from iapf.analysis.agreement import Branches, Judged, judge
from iapf.analysis.ties import tie_probe
from iapf.jobs.envelope_grid import ENVS, vary
from iapf.sim.loop import RunResult, simulate
from iapf.sim.plant import KinematicPlant
from iapf.sim.registry import make_plant
from iapf.world.robot import load_robot_spec
from iapf.world.scenario import Scenario, resolve_scenario


def _probe(scenario: Scenario, planner: str, ideal: RunResult) -> Branches:
    """The tie probe of ``ideal``."""
    return tie_probe(scenario, planner, Judged.of_result(ideal))


def _side(xy: object, start: tuple[float, float], goal: tuple[float, float]) -> str:
    """``left`` or ``right`` of the start-goal line: where the path strayed furthest."""
    path = np.asarray(xy, dtype=float)
    (sx, sy), (gx, gy) = start, goal
    cross = (gx - sx) * (path[:, 1] - sy) - (gy - sy) * (path[:, 0] - sx)
    return "left" if cross.max() > -cross.min() else "right"


def main(
    planner: str,
    settings: list[tuple[str, float]],
    envs: list[str],
    robot: str | None,
    ties: bool = False,
) -> None:
    for env in envs:
        base = resolve_scenario(env)
        if robot is not None:
            base = base.model_copy(update={"robot": load_robot_spec(robot)})
        for axis, value in settings:
            scenario = vary(base, axis, value)
            ideal = simulate(scenario, planner, KinematicPlant())
            ends = ((scenario.start.x, scenario.start.y), (scenario.goal.x, scenario.goal.y))
            probe = functools.cache(functools.partial(_probe, scenario, planner, ideal))
            for engine in ("bullet", "mujoco"):
                plant = make_plant(engine)
                try:
                    run = simulate(scenario, planner, plant)
                finally:
                    plant.close()
                verdict = judge(
                    Judged.of_result(ideal), Judged.of_result(run), probe=probe if ties else None
                )
                ti, tp = ideal.metrics.time_to_goal_s, run.metrics.time_to_goal_s
                print(
                    f"{env} {planner} {axis}={value:g} {engine} "
                    f"{ideal.reason.value}/{run.reason.value} "
                    f"T {ti:.2f} {tp:.2f} ({(tp - ti) / ti:+.1%}) "
                    f"Fréchet {verdict.frechet_m:.3f} RMS {verdict.rms_m:.3f} "
                    f"saturated {run.extras.get('torque_saturated_fraction', 0.0):.3f} "
                    f"slip {run.extras.get('slip_peak_mps', 0.0):.2f} "
                    f"sides {_side(ideal.trajectory.xy, *ends)}/{_side(run.trajectory.xy, *ends)} "
                    f"{verdict.agreement}",
                    flush=True,
                )


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("planner")
    parser.add_argument("settings", nargs="*", help="AXIS=VALUE envelope settings")
    parser.add_argument("--envs", default=",".join(ENVS))
    parser.add_argument("--robot", default=None, help="a robot spec name in sim_assets/")
    parser.add_argument("--ties", action="store_true", help="probe a failing pair for a tie")
    args = parser.parse_args()
    pairs = [a.split("=", 1) for a in args.settings]
    settings = [("default", 0.0), *((a, float(v)) for a, v in pairs)]
    main(args.planner, settings, args.envs.split(","), args.robot, args.ties)
