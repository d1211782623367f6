"""``iapf run SCENARIO --planner P --plant K --out DIR``: one run, written to DIR."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from iapf.cli._common import add_force
from iapf.core.hashing import slug
from iapf.core.text import visible
from iapf.jobs.config import RunConfig, make_config
from iapf.jobs.run import run
from iapf.sim.registry import planner_names, plant_names


def register(sub: Any) -> None:
    """Add the ``run`` subcommand."""
    p: argparse.ArgumentParser = sub.add_parser(
        "run", help="run one scenario with one planner on one plant"
    )
    p.add_argument("scenario", help="bundled name (EN1..EN6) or a scenario YAML file")
    p.add_argument("--planner", choices=planner_names(), default="iapf", help="the planner")
    p.add_argument("--plant", choices=plant_names(), default="kinematic", help="the plant")
    p.add_argument(
        "--out",
        type=Path,
        default=None,
        help="output folder (default: run-SCENARIO-PLANNER-PLANT, one folder per job, so a "
        "second run of another scenario does not collide with the first)",
    )
    p.add_argument(
        "--sensing",
        choices=("truth", "lidar"),
        default=None,
        help="what the planner sees: the true obstacles, or the laser's (default: the scenario's)",
    )
    p.add_argument("--gui", action="store_true", help="open PyBullet's window (bullet plant)")
    add_force(p)
    p.add_argument(
        "--animate",
        action="store_true",
        help="write animation.gif (+ .mp4); a bullet run is drawn over its ideal twin, "
        "with the simulated robot's camera frames",
    )
    p.add_argument(
        "--check",
        action="store_true",
        help="exit with status 1 when the run does not reach the goal (for scripts)",
    )
    p.set_defaults(func=_main)


def config_from_args(args: argparse.Namespace) -> RunConfig:
    """The job configuration the arguments describe."""
    path = Path(args.scenario)
    scenario = str(path.absolute()) if path.exists() else args.scenario  # any cwd can reproduce
    config = make_config(
        "run",
        {
            "scenario": scenario,
            "planner": args.planner,
            "plant": args.plant,
            "animate": args.animate,
            "sensing": args.sensing,
        },
    )
    assert isinstance(config, RunConfig)
    return config


def default_out(args: argparse.Namespace) -> Path:
    """``run-<scenario>-<planner>-<plant>`` in the current folder (names made safe)."""
    stem = slug(Path(args.scenario).stem)
    return Path(f"run-{stem}-{slug(args.planner)}-{slug(args.plant)}")


def _main(args: argparse.Namespace) -> int:
    out = default_out(args) if args.out is None else args.out
    done = run(config_from_args(args), out, force=args.force, gui=args.gui)
    result = done.result
    m = result.metrics
    print(
        visible(
            f"{result.scenario} {result.planner} {result.plant}: {result.reason.value} "
            f"({result.message}); D_trav {m.d_trav_m:.2f} m, E_rg {m.e_rg_m:.3f} m, "
            f"D_min {m.d_min_m:.2f} m, clearance {m.clearance_min_m:.2f} m"
        )
    )
    print(visible(f"wrote {', '.join(str(f) for f in done.files)}"))
    return 1 if args.check and not result.success else 0
