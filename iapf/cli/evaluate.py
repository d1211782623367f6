"""``iapf evaluate --out DIR``: EN1-EN6 x planners x plants, with tables and figures."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from iapf.batch.options import check_workers
from iapf.cli._common import add_force, interrupted, name_list
from iapf.cli._progress import RunBar, resumed_desc
from iapf.core.errors import IapfError
from iapf.jobs.config import DEFAULT_PLANNERS, DEFAULT_PLANTS, EvaluateConfig, make_config
from iapf.jobs.evaluate import evaluate
from iapf.sim.record import RunRecord
from iapf.sim.registry import planner_names, plant_names


def register(sub: Any) -> None:
    """Add the ``evaluate`` subcommand."""
    p: argparse.ArgumentParser = sub.add_parser(
        "evaluate",
        help="run the bundled scenarios with every planner on every plant (ideal, Bullet, MuJoCo)",
    )
    p.add_argument("--out", type=Path, default=Path("results"), help="output folder")
    p.add_argument("--planners", type=name_list(planner_names()), default=DEFAULT_PLANNERS)
    p.add_argument("--plants", type=name_list(plant_names()), default=DEFAULT_PLANTS)
    p.add_argument("--scenario", type=Path, action="append", help="scenario file (repeatable)")
    p.add_argument(
        "--workers", type=int, default=2, help="worker processes (default 2; 0 runs in this one)"
    )
    p.add_argument("--no-figures", action="store_true", help="skip the figures")
    p.add_argument("--retry-failed", action="store_true", help="rerun runs stored as failed")
    add_force(p)
    p.add_argument(
        "--animate",
        action="store_true",
        help="animate the IAPF runs, every plant's robot overlaid and labelled",
    )
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=_main)


def config_from_args(args: argparse.Namespace) -> EvaluateConfig:
    """The job configuration the arguments describe."""
    data = {
        "scenarios": [str(p.absolute()) for p in args.scenario or []],  # any cwd can reproduce
        "planners": list(args.planners),
        "plants": list(args.plants),
        "figures": not args.no_figures,
        "animate": args.animate,
    }
    config = make_config("evaluate", data)
    assert isinstance(config, EvaluateConfig)
    return config


def _main(args: argparse.Namespace) -> int:
    if args.workers < 0:
        raise IapfError(f"--workers must be at least 0, got {args.workers}")
    check_workers(args.workers)
    config = config_from_args(args)
    bar = RunBar(desc="evaluate", quiet=args.quiet)

    def on_record(record: RunRecord) -> None:
        bar.advance(failed=not record.done or record.reason == "fault")

    def on_start(todo: int, skipped: int) -> None:
        bar.start(todo, desc=resumed_desc("evaluate", skipped))

    try:
        with bar:
            ev = evaluate(
                config,
                args.out,
                workers=args.workers,
                force=args.force,
                retry_failed=args.retry_failed,
                on_record=on_record,
                on_start=on_start,
            )
    except KeyboardInterrupt:
        return interrupted(args.out)
    reached = sum(r.reason == "reached" for r in ev.records)
    print(
        f"{len(ev.records)} runs ({ev.skipped} already stored), {reached} reached the goal, "
        f"{ev.failed} failed; wrote {len(ev.files)} files to {args.out}"
    )
    print(f"report: {ev.index}")
    return 1 if ev.failed else 0
