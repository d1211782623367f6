"""How the BARN task's rates were chosen: each world's outcome and time at one control
period and physics step, against the package's defaults.

For every world of a BARN folder, ``route-iapf`` (or PLANNER) drives the Jackal on
PLANT once per setting; each setting is compared world by world with its reference:

- on the kinematic plant, control periods 0.01 s (the package's default, reference),
  0.02 s and 0.05 s;
- on a physics plant, the control period 0.05 s with physics steps 0.5 ms (the
  package's default, reference), 1 ms and 2 ms.

Printed per setting: runs whose outcome differs from the reference's, successes, the
median, 90th percentile and largest difference of the time of runs that reached the
goal in both, and the real-time factor of the pass (simulated over wall time, summed).
docs/barn.md, "Rates", shows the output and the command.

Usage::

    python scripts/barn_rates.py BARN kinematic|bullet|mujoco [--planner route-iapf] [--workers 2]
"""

from __future__ import annotations

import argparse
import dataclasses
from concurrent.futures import ProcessPoolExecutor

import numpy as np

from iapf.batch.spec import RunSpec
from iapf.batch.worker import execute
from iapf.world.barn import TASK, barn_scenario, world_indices

#: (control period [s], physics step [s]) per plant; the first is the reference.
SETTINGS = {
    "kinematic": [(0.01, TASK.physics_dt), (0.02, TASK.physics_dt), (0.05, TASK.physics_dt)],
    "physics": [(0.05, 0.0005), (0.05, 0.001), (0.05, 0.002)],
}


def run_one(job: tuple[str, int, str, str, float, float]) -> tuple[int, str, float, float]:
    """(world, reason, simulated time [s], wall time [s]) of one run."""
    folder, world, planner, plant, period, step = job
    task = dataclasses.replace(TASK, control_period=period, physics_dt=step)
    outcome = execute(RunSpec(barn_scenario(folder, world, "jackal", task), planner, plant))
    if outcome.metrics is None:
        raise RuntimeError(f"world {world}: {outcome.error}")
    return world, outcome.reason, outcome.metrics.sim_time_s, outcome.wall_time_s


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("folder")
    parser.add_argument("plant", choices=["kinematic", "bullet", "mujoco"])
    parser.add_argument("--planner", default="route-iapf")
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args()
    worlds = world_indices(args.folder)
    settings = SETTINGS["kinematic" if args.plant == "kinematic" else "physics"]
    results = {}
    with ProcessPoolExecutor(args.workers) as pool:
        for period, step in settings:
            jobs = [(args.folder, k, args.planner, args.plant, period, step) for k in worlds]
            results[(period, step)] = {r[0]: r for r in pool.map(run_one, jobs)}
    reference = results[settings[0]]
    print(f"{args.planner} on {args.plant}, {len(worlds)} worlds; reference {settings[0]}")
    print(
        "| control period | physics step | outcome differs | reached "
        "| median / p90 / max |dt| | real-time factor |"
    )
    print("|---|---|---|---|---|---|")
    for (period, step), runs in results.items():
        differs = sum(runs[k][1] != reference[k][1] for k in worlds)
        reached = sum(runs[k][1] == "reached" for k in worlds)
        both = [k for k in worlds if runs[k][1] == reference[k][1] == "reached"]
        gaps = np.abs([runs[k][2] - reference[k][2] for k in both])
        factor = sum(r[2] for r in runs.values()) / sum(r[3] for r in runs.values())
        spread = (
            f"{np.median(gaps):.2f} / {np.percentile(gaps, 90):.2f} / {gaps.max():.2f} s"
            if len(gaps)
            else "-"
        )
        cells = [f"{period:g} s", f"{step * 1000:g} ms", str(differs), str(reached), spread]
        print("| " + " | ".join([*cells, f"{factor:.1f}"]) + " |")


if __name__ == "__main__":
    main()
