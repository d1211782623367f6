"""Outcomes under sensing: truth and lidar, side by side (docs/sensing.md's tables).

Usage: ``python scripts/sensing_compare.py PLANT PLANNERS SCENES`` with comma lists,
scenes as bundled names (en1..en6) or ``BARN-K`` (the carried BARN worlds, Jackal);
``--time-limit S`` caps each run (the speed figures). One line per run.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from iapf.sim.loop import simulate
from iapf.sim.registry import make_plant
from iapf.world.barn import barn_scenario
from iapf.world.scenario import Scenario, resolve_scenario

BARN = Path(__file__).resolve().parents[1] / "tests" / "data" / "barn"


def _scene(name: str) -> Scenario:
    if name.upper().startswith("BARN-"):
        return barn_scenario(BARN, int(name[5:]), "jackal")
    return resolve_scenario(name.upper())


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("plant")
    parser.add_argument("planners")
    parser.add_argument("scenes")
    parser.add_argument("--time-limit", type=float, default=None)
    args = parser.parse_args()
    for name in args.scenes.split(","):
        scene = _scene(name)
        if args.time_limit is not None:
            limit = scene.simulation.__class__(time_limit=args.time_limit)
            scene = scene.model_copy(update={"simulation": limit})
        for planner in args.planners.split(","):
            for sensing in ("truth", "lidar"):
                plant = make_plant(args.plant)
                started = time.perf_counter()
                result = simulate(scene.model_copy(update={"sensing": sensing}), planner, plant)
                wall = time.perf_counter() - started
                plant.close()
                t = float(result.trajectory.t[-1])
                print(
                    f"{name} {planner} {sensing}: {result.reason.value} t={t:.1f}s "
                    f"wall={wall:.1f}s rtf={t / wall:.2f}",
                    flush=True,
                )


if __name__ == "__main__":
    main()
