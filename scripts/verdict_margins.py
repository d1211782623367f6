"""The figures the verdict's tolerances were chosen from: each pair's parts, measured.

For each scene, setting and engine it runs the planner on the kinematic plant and on
the engine and prints both outcomes, the times to goal and their difference, the
discrete Fréchet distance, the time-aligned RMS distance, the torque saturation and
the peak wheel slip, and the verdict (:func:`iapf.analysis.agreement.judge`, without
the tie probe). Settings are envelope axes (:func:`iapf.jobs.envelope_grid.vary`).

Usage::

    python scripts/verdict_margins.py iapf [payload_kg=40 a_max_mps2=10 ...]
        [--envs EN1,EN3] [--robot turtlebot3_burger]
"""

from __future__ import annotations

import argparse

from iapf.analysis.agreement import Judged, judge
from iapf.jobs.envelope_grid import ENVS, vary
from iapf.sim.loop import simulate
from iapf.sim.plant import KinematicPlant
from iapf.sim.registry import make_plant
from iapf.world.robot import load_robot_spec
from iapf.world.scenario import resolve_scenario


def main(
    planner: str, settings: list[tuple[str, float]], envs: list[str], robot: str | None
) -> None:
    for env in envs:
        base = resolve_scenario(env)
        if robot is not None:
            base = base.model_copy(update={"robot": load_robot_spec(robot)})
        for axis, value in settings:
            scenario = vary(base, axis, value)
            ideal = simulate(scenario, planner, KinematicPlant())
            for engine in ("bullet", "mujoco"):
                plant = make_plant(engine)
                try:
                    run = simulate(scenario, planner, plant)
                finally:
                    plant.close()
                verdict = judge(Judged.of_result(ideal), Judged.of_result(run))
                ti, tp = ideal.metrics.time_to_goal_s, run.metrics.time_to_goal_s
                print(
                    f"{env} {planner} {axis}={value:g} {engine} "
                    f"{ideal.reason.value}/{run.reason.value} "
                    f"T {ti:.2f} {tp:.2f} ({(tp - ti) / ti:+.1%}) "
                    f"Fréchet {verdict.frechet_m:.3f} RMS {verdict.rms_m:.3f} "
                    f"saturated {run.extras.get('torque_saturated_fraction', 0.0):.3f} "
                    f"slip {run.extras.get('slip_peak_mps', 0.0):.2f} {verdict.agreement}",
                    flush=True,
                )


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("planner")
    parser.add_argument("settings", nargs="*", help="AXIS=VALUE envelope settings")
    parser.add_argument("--envs", default=",".join(ENVS))
    parser.add_argument("--robot", default=None, help="a robot spec name in sim_assets/")
    args = parser.parse_args()
    pairs = [a.split("=", 1) for a in args.settings]
    settings = [("default", 0.0), *((a, float(v)) for a, v in pairs)]
    main(args.planner, settings, args.envs.split(","), args.robot)
