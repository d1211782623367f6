"""``iapf barn DIR --out OUT``: the BARN benchmark's worlds, every planner on every plant.

DIR is a BARN folder as the challenge ships it (``world_K.world``,
``path_files/path_K.npy``). Writes into OUT the batch store (resumable: run the same
command again after an interruption), the challenge's tables and figure, the worst
worlds animated, ``manifest.json`` (``iapf reproduce OUT`` runs it again) and
``index.html`` (see :mod:`iapf.jobs.barn`). ``--export EXP`` writes each selected
world as a scenario file ``iapf run`` accepts. Examples::

    iapf barn BARN --sample 50 --seed 1 --planners dwa --plants kinematic,bullet --out b50
    iapf barn BARN --worlds 0-9 --export scenarios_barn
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from iapf.batch import make_factory
from iapf.batch.barn import export_scenarios
from iapf.cli._common import add_force, interrupted, name_list, print_store_job
from iapf.cli._progress import with_progress
from iapf.jobs.barn import barn, barn_worlds
from iapf.jobs.config import BarnConfig, make_config
from iapf.sim.registry import planner_names, plant_names


def register(sub: Any) -> None:
    """Add the ``barn`` subcommand."""
    p: argparse.ArgumentParser = sub.add_parser(
        "barn", help="BARN benchmark: its worlds, the challenge's task and score, every plant"
    )
    defaults = BarnConfig(folder=".")
    p.add_argument("folder", type=Path, help="BARN folder (world_K.world, path_files/)")
    p.add_argument("--out", type=Path, default=None, help="output folder (and run store)")
    p.add_argument("--export", type=Path, default=None, help="write scenario files here")
    p.add_argument(
        "--worlds", default="", help="world numbers, e.g. 0-299 or 0,2,10-20 (default: all)"
    )
    p.add_argument("--sample", type=int, default=0, help="uniform sample of N worlds (seeded)")
    p.add_argument("--seed", type=int, default=0, help="seed of the sample (default 0)")
    p.add_argument("--robot", default=defaults.robot, help=f"robot (default {defaults.robot})")
    p.add_argument(
        "--planners",
        type=name_list(planner_names()),
        default=defaults.planners,
        help=f"comma-separated (default: {','.join(defaults.planners)})",
    )
    p.add_argument(
        "--plants",
        type=name_list(plant_names()),
        default=defaults.plants,
        help=f"comma-separated (default: {','.join(defaults.plants)})",
    )
    p.add_argument("--animate", type=int, default=3, help="animate the N worst worlds (default 3)")
    p.add_argument(
        "--sensing",
        choices=("truth", "lidar"),
        default="truth",
        help="what the planners see: the true cylinders, or the laser's (default truth)",
    )
    p.add_argument("--no-figures", action="store_true", help="no figure")
    p.add_argument("--workers", type=int, default=None, help="processes (0: in this process)")
    p.add_argument("--scheduler", default=None, help="Dask scheduler address (instead of a pool)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    add_force(p)
    p.set_defaults(func=_main)


def config_from_args(args: argparse.Namespace) -> BarnConfig:
    """The job configuration the arguments describe (executor options left out)."""
    data = {
        "folder": str(args.folder),
        "worlds": args.worlds,
        "sample": args.sample,
        "seed": args.seed,
        "robot": args.robot,
        "planners": list(args.planners),
        "plants": list(args.plants),
        "figures": not args.no_figures,
        "animate": args.animate,
        "sensing": args.sensing,
    }
    config = make_config("barn", data)
    assert isinstance(config, BarnConfig)
    return config


def _main(args: argparse.Namespace) -> int:
    if args.out is None and args.export is None:
        print("iapf barn: error: give --out DIR (to run) and/or --export DIR", file=sys.stderr)
        return 2
    config = config_from_args(args)
    if args.export is not None:
        written = export_scenarios(barn_worlds(config), args.export, config.robot)
        print(f"exported {len(written)} scenario files to {args.export}")
        if args.out is None:
            return 0
    factory = make_factory(args.workers, args.scheduler)
    try:
        done = with_progress(
            "barn",
            factory,
            lambda on_record, on_start: barn(
                config, args.out, factory, force=args.force, on_record=on_record, on_start=on_start
            ),
            quiet=args.quiet,
        )
    except KeyboardInterrupt:
        return interrupted(args.out)
    report = done.report
    return print_store_job(
        f"barn: {len(done.worlds)} worlds, {report.total} runs ({report.skipped} already stored, "
        f"{report.failed} failed) in {report.wall_time_s:.0f} s",
        done,
    )
