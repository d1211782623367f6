"""``iapf batch``: many runs headless, resumable, on a process pool or a Dask cluster.

Examples::

    iapf batch --random 500 --seed 1 --out study          # IAPF vs TAPF, both plants
    iapf batch --scenarios scenarios/ --sweep xi=1,2,4 --sweep r=1,1.5,2 --out sweep
    iapf batch --random 100 --plants kinematic --scheduler tcp://10.0.0.5:8786 --out big

Running the same command again skips what is already stored in ``--out``.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path
from typing import Any

from iapf.batch import BatchError, GroupSummary, make_factory
from iapf.batch.options import DEFAULT_RUN_TIMEOUT, scene_config
from iapf.cli._common import add_force, add_sensing, interrupted
from iapf.cli._progress import with_progress
from iapf.jobs.batch import batch, batch_plan
from iapf.jobs.config import BatchConfig, JobConfigError, make_config
from iapf.sim.registry import PAIR_PLANTS, PAPER_PLANNERS


def _names(text: str) -> tuple[str, ...]:
    return tuple(n.strip() for n in text.split(",") if n.strip())


def _range(text: str) -> tuple[float, float]:
    lo, sep, hi = text.partition("-")
    try:
        a = float(lo)
        b = float(hi) if sep else a
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not NUMBER or MIN-MAX") from None
    return a, b


def register(sub: Any) -> None:
    """Add the ``batch`` subcommand."""
    p: argparse.ArgumentParser = sub.add_parser(
        "batch",
        help="run many scenarios x planners x parameters x plants into a resumable store",
        description=__doc__,
    )
    src = p.add_argument_group("sources")
    src.add_argument(
        "--scenarios",
        type=Path,
        action="append",
        default=[],
        metavar="DIR",
        help="folder of scenario files (repeatable)",
    )
    src.add_argument("--random", type=int, default=0, metavar="N", help="N random scenes")
    src.add_argument("--seed", type=int, default=0, help="seed of the random scenes (default 0)")
    src.add_argument(
        "--sweep",
        action="append",
        default=[],
        metavar="NAME=V1,V2,...",
        help="grid over a parameter: xi, r, n, eta, ... or SECTION.FIELD "
        "(SECTION a planner's parameter section, as tapf., iapf., dwa., or controller., "
        "simulation., physics.); repeatable",
    )
    scene = p.add_argument_group("random scenes")
    scene.add_argument(
        "--obstacles",
        type=_range,
        default=None,
        metavar="MIN-MAX",
        help="obstacle count (default 1-8)",
    )
    scene.add_argument(
        "--radius",
        type=_range,
        default=None,
        metavar="MIN-MAX",
        help="obstacle radius [m] (default 0.3-0.7)",
    )
    scene.add_argument(
        "--min-gap",
        type=float,
        default=None,
        metavar="M",
        help="smallest gap between obstacles [m] (default 0.5)",
    )
    scene.add_argument(
        "--clearance",
        type=float,
        default=None,
        metavar="M",
        help="obstacle clearance of start and goal [m] (default 1.0)",
    )
    scene.add_argument(
        "--moving-fraction",
        type=float,
        default=None,
        metavar="F",
        help="probability that an obstacle moves (default 0)",
    )
    scene.add_argument(
        "--time-limit",
        type=float,
        default=None,
        metavar="S",
        help="simulation time limit of random scenes [s] (default 60)",
    )
    runs = p.add_argument_group("runs")
    runs.add_argument(
        "--planners",
        type=_names,
        default=PAPER_PLANNERS,
        help=f"comma-separated (default {','.join(PAPER_PLANNERS)})",
    )
    runs.add_argument(
        "--plants",
        type=_names,
        default=PAIR_PLANTS,
        help=f"comma-separated (default {','.join(PAIR_PLANTS)})",
    )
    runs.add_argument(
        "--workers",
        type=int,
        default=None,
        metavar="N",
        help="local worker processes (default: CPU count; 0 runs in this process)",
    )
    runs.add_argument(
        "--scheduler",
        default=None,
        metavar="ADDRESS",
        help="run on an existing Dask cluster (needs iapf[cluster])",
    )
    runs.add_argument(
        "--scheduler-timeout",
        type=float,
        default=10.0,
        metavar="S",
        help="how long to wait for the Dask scheduler [s] (default 10)",
    )
    runs.add_argument(
        "--run-timeout",
        type=float,
        default=DEFAULT_RUN_TIMEOUT,
        metavar="S",
        help="wall-clock limit of one run [s]; a run past it is recorded as failed and the "
        f"batch goes on (default {DEFAULT_RUN_TIMEOUT:g})",
    )
    add_sensing(runs)
    runs.add_argument("--retry-failed", action="store_true", help="rerun runs stored as failed")
    out = p.add_argument_group("output")
    out.add_argument(
        "--out",
        type=Path,
        default=Path("batch"),
        metavar="DIR",
        help="store and exports (default ./batch)",
    )
    out.add_argument("--no-figures", action="store_true", help="skip the figures")
    out.add_argument("--quiet", action="store_true", help="no progress bar")
    add_force(out)
    p.set_defaults(func=_main)


def _scene(args: argparse.Namespace) -> dict[str, Any]:
    updates: dict[str, Any] = {}
    if args.obstacles is not None:
        lo, hi = args.obstacles
        if lo != int(lo) or hi != int(hi):
            raise BatchError(f"--obstacles takes whole numbers, got {lo:g}-{hi:g}")
        updates |= {"min_obstacles": int(lo), "max_obstacles": int(hi)}
    if args.radius is not None:
        updates |= {"min_radius": args.radius[0], "max_radius": args.radius[1]}
    for flag, name in (
        ("min_gap", "min_gap"),
        ("clearance", "endpoint_clearance"),
        ("moving_fraction", "moving_fraction"),
        ("time_limit", "time_limit"),
    ):
        if getattr(args, flag) is not None:
            updates[name] = getattr(args, flag)
    return updates


def config_from_args(args: argparse.Namespace) -> BatchConfig:
    """The job configuration the arguments describe (executor options left out)."""
    scene = _scene(args)
    scene_config(scene)  # a bad random-scene option: one line naming its flag
    data = {
        "scenario_dirs": [str(d.absolute()) for d in args.scenarios],  # any cwd can reproduce
        "random": args.random,
        "seed": args.seed,
        "scene": scene,
        "sweep": list(args.sweep),
        "planners": list(args.planners),
        "plants": list(args.plants),
        "figures": not args.no_figures,
        "sensing": list(args.sensing),
    }
    try:
        config = make_config("batch", data)
    except JobConfigError as exc:
        if "scene" in str(exc).split(":")[0]:
            raise BatchError(f"bad random-scene option: {exc}") from None
        raise
    assert isinstance(config, BatchConfig)
    return config


def _fmt(value: float, digits: int = 2) -> str:
    return "-" if math.isnan(value) else f"{value:.{digits}f}"


def _table(summaries: tuple[GroupSummary, ...]) -> str:
    head = (
        f"{'planner':<19}{'plant':<10}{'runs':>6}{'fail':>6}  {'success [95% CI]':<22}"
        f"{'collide':>8}{'D_trav m':>14}{'D_min m':>14}{'Frechet med m':>15}"
    )
    lines = [head, "-" * len(head)]
    for s in summaries:
        ci = f"{_fmt(s.success_rate)} [{_fmt(s.success_ci95_low)}, {_fmt(s.success_ci95_high)}]"
        name = s.planner if s.sensing == "truth" else f"{s.planner} ({s.sensing})"
        lines.append(
            f"{name:<19}{s.plant:<10}{s.runs:>6}{s.failed:>6}  {ci:<22}"
            f"{_fmt(s.collision_rate):>8}"
            f"{_fmt(s.d_trav_mean_m) + ' ± ' + _fmt(s.d_trav_std_m):>14}"
            f"{_fmt(s.d_min_mean_m) + ' ± ' + _fmt(s.d_min_std_m):>14}"
            f"{_fmt(s.frechet_median_m, 3):>15}"
        )
    return "\n".join(lines)


def _main(args: argparse.Namespace) -> int:
    config = config_from_args(args)
    batch_plan(config)  # refuse a bad plan before connecting to anything
    factory = make_factory(args.workers, args.scheduler, args.scheduler_timeout, args.run_timeout)
    try:
        done = with_progress(
            "batch",
            factory,
            lambda on_record, on_start: batch(
                config,
                args.out,
                factory,
                force=args.force,
                retry_failed=args.retry_failed,
                on_record=on_record,
                on_start=on_start,
            ),
            quiet=args.quiet,
        )
    except KeyboardInterrupt:
        return interrupted(args.out)
    report, exported = done.report, done.exported
    print(
        f"{report.total} runs: {report.done} done and {report.failed} failed now, "
        f"{report.skipped} already stored ({factory.kind}, {report.wall_time_s:.1f} s)"
    )
    if report.timed_out:
        print(f"{len(report.timed_out)} run(s) passed --run-timeout; see error in runs.csv")
    if report.died:
        print(
            f"{len(report.died)} run(s) killed their worker process; see status/error in runs.csv"
        )
    print(_table(exported.summaries))
    print(
        f"wrote {exported.runs_csv}, {exported.summary_csv}, "
        f"{len(exported.figures)} figure(s) and {done.manifest}"
    )
    print(f"report: {done.index}")
    return 0
