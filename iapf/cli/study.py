"""``iapf study --out DIR``: the robustness study (random scenes, every planner, both plants).

Writes into DIR the batch store (resumable: run the same command again after an
interruption), ``runs.csv`` and ``summary.csv`` of the batch engine, the study's own
``study.csv``, ``study_by_count.csv``, ``study.md`` and ``success_vs_obstacles.png``
(see :mod:`iapf.batch.study`), and ``manifest.json``, so ``iapf reproduce DIR`` can run
it again.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from iapf.batch import make_factory
from iapf.batch.study import StudyConfig
from iapf.cli._common import add_force, add_sensing, interrupted, name_list
from iapf.cli._progress import with_progress
from iapf.jobs.config import StudyJobConfig, make_config
from iapf.jobs.study import study
from iapf.sim.registry import PAIR_PLANTS, planner_names, plant_names


def register(sub: Any) -> None:
    """Add the ``study`` subcommand."""
    p: argparse.ArgumentParser = sub.add_parser(
        "study",
        help="robustness study: every planner on random solvable scenes, on each plant",
        description=__doc__,
    )
    p.add_argument("--out", type=Path, required=True, help="output folder (and run store)")
    p.add_argument("--seed", type=int, default=StudyConfig().seed, help="scene seed (default 2000)")
    p.add_argument(
        "--scenes-per-count",
        type=int,
        default=StudyConfig().scenes_per_count,
        help="random solvable scenes for each obstacle count",
    )
    p.add_argument(
        "--max-obstacles",
        type=int,
        default=StudyConfig().max_obstacles,
        help="obstacle counts 1..N are studied",
    )
    p.add_argument(
        "--planners",
        type=name_list(planner_names()),
        default=planner_names(),
        help="comma-separated (default: all)",
    )
    p.add_argument(
        "--plants",
        type=name_list(plant_names()),
        default=PAIR_PLANTS,
        help=f"comma-separated (default: {','.join(PAIR_PLANTS)})",
    )
    add_sensing(p)
    p.add_argument("--workers", type=int, default=None, help="processes (0: in this process)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    add_force(p)
    p.set_defaults(func=_main)


def config_from_args(args: argparse.Namespace) -> StudyJobConfig:
    """The job configuration the arguments describe (executor options left out)."""
    data = {
        "seed": args.seed,
        "scenes_per_count": args.scenes_per_count,
        "max_obstacles": args.max_obstacles,
        "planners": list(args.planners),
        "plants": list(args.plants),
        "sensing": list(args.sensing),
    }
    config = make_config("study", data)
    assert isinstance(config, StudyJobConfig)
    return config


def _main(args: argparse.Namespace) -> int:
    config = config_from_args(args)
    factory = make_factory(args.workers)
    try:
        done = with_progress(
            "study",
            factory,
            lambda on_record, on_start: study(
                config, args.out, factory, force=args.force, on_record=on_record, on_start=on_start
            ),
            quiet=args.quiet,
        )
    except KeyboardInterrupt:
        return interrupted(args.out)
    report = done.report
    print(
        f"study: {done.scenes} scenes, {report.total} runs ({report.skipped} already stored, "
        f"{report.failed} failed) in {report.wall_time_s:.0f} s",
        file=sys.stderr,
    )
    print(done.markdown.read_text(encoding="utf-8"), end="")
    for path in (done.exported.runs_csv, done.exported.summary_csv, *done.written):
        print(f"wrote {path}")
    print(f"wrote {done.manifest}")
    print(f"report: {done.index}")
    return 0
