"""``iapf envelope --out DIR``: where the kinematic result holds under physics.

Writes into DIR the run store (``DIR/store``, resumable: run the same command again
after an interruption), ``envelope.csv``, ``envelope.md``, one heatmap per planner and
``manifest.json``, so ``iapf reproduce DIR`` can run it again.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from iapf.batch import make_factory
from iapf.cli._common import add_force, interrupted
from iapf.cli._progress import with_progress
from iapf.jobs.config import EnvelopeConfig, make_config
from iapf.jobs.envelope import envelope
from iapf.jobs.envelope_grid import AXES, ENVS, PLANNERS


def _names(text: str) -> list[str]:
    return [t.strip() for t in text.split(",") if t.strip()]


def register(sub: Any) -> None:
    """Add the ``envelope`` subcommand."""
    p: argparse.ArgumentParser = sub.add_parser(
        "envelope",
        help="sweep friction, torque, payload, acceleration and latency; judge agreement",
    )
    p.add_argument("--out", type=Path, required=True, help="output folder (resumable)")
    p.add_argument(
        "--envs",
        type=_names,
        default=list(ENVS),
        help="comma-separated bundled scene names or scenario files (default EN1-EN6)",
    )
    p.add_argument("--planners", type=_names, default=list(PLANNERS), help="any of iapf, tapf")
    p.add_argument("--axes", type=_names, default=list(AXES), help=f"any of {', '.join(AXES)}")
    p.add_argument(
        "--sensing",
        choices=("truth", "lidar"),
        default="truth",
        help="what the planners see: the true obstacles, or the laser's (default truth)",
    )
    p.add_argument("--workers", type=int, default=None, help="processes (0: in this one)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    add_force(p)
    p.set_defaults(func=_main)


def _scene(name: str) -> str:
    """A scenario file as an absolute path (any cwd can reproduce); a name as given."""
    path = Path(name)
    return str(path.absolute()) if path.is_file() else name


def config_from_args(args: argparse.Namespace) -> EnvelopeConfig:
    """The job configuration the arguments describe (executor options left out)."""
    data = {
        "envs": [_scene(e) for e in args.envs],
        "planners": list(args.planners),
        "axes": list(args.axes),
        "sensing": args.sensing,
    }
    config = make_config("envelope", data)
    assert isinstance(config, EnvelopeConfig)
    return config


def _main(args: argparse.Namespace) -> int:
    config = config_from_args(args)
    factory = make_factory(args.workers)
    try:
        done = with_progress(
            "envelope",
            factory,
            lambda on_record, on_start: envelope(
                config, args.out, factory, force=args.force, on_record=on_record, on_start=on_start
            ),
            quiet=args.quiet,
        )
    except KeyboardInterrupt:
        return interrupted(args.out)
    ideal = [c for c in done.cells if c.reference == "kinematic"]
    print(
        f"{sum(c.agrees for c in ideal)} of {len(ideal)} physics runs agree with their "
        f"ideal run; wrote {', '.join(str(p) for p in done.files.values())}"
    )
    return 0
