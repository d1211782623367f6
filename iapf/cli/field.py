"""``iapf field SCENARIO --planner P``: the field map and the field's traps, before a run.

Writes ``field_<scenario>_<planner>.png`` (contours of U, force directions, the
critical points marked) to ``--out`` and prints the local minima of U other than
the goal and the stationary points that are not minima (saddles, near-zeros of the
force), so a user sees whether a scene will trap the planner. ``--json`` prints the
same list as one JSON object instead.
"""

from __future__ import annotations

import argparse
import json
import math
import re
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from iapf.analysis.minima import CriticalPoint, scene_minima
from iapf.core.errors import IapfError
from iapf.provenance.outdir import check_out
from iapf.world.scenario import resolve_scenario


def register(sub: Any) -> None:
    """Add the ``field`` subcommand."""
    p: argparse.ArgumentParser = sub.add_parser(
        "field",
        help="field map of one planner in one scenario, and its local minima other than the goal",
        description=(
            "Write the field map PNG (contours of U, force direction, obstacles, goal, "
            "critical points) and list the local minima of U other than the goal and the "
            "stationary points that are not minima (where a robot can stall)."
        ),
    )
    p.add_argument("scenario", help="bundled name (EN1..EN6) or a scenario YAML file")
    p.add_argument(
        "--planner",
        default="iapf",
        help="a planner that declares a field to map (default: iapf); another is refused "
        "with the list of those that do",
    )
    p.add_argument("--out", type=Path, default=Path("."), help="output folder (default: .)")
    p.add_argument(
        "--time",
        type=float,
        default=0.0,
        metavar="T",
        help="time at which moving obstacles are placed [s] (default: 0)",
    )
    p.add_argument(
        "--resolution", type=float, default=0.05, metavar="M", help="grid step [m] (default: 0.05)"
    )
    p.add_argument(
        "--margin",
        type=float,
        default=None,
        metavar="M",
        help="margin around the scene [m] (default: the field's reach, so every point "
        "where the field can hold a minimum is mapped)",
    )
    p.add_argument("--json", action="store_true", help="print the critical points as JSON")
    p.set_defaults(func=_main)


def figure_name(scenario: str, planner: str) -> str:
    """``field_<scenario>_<planner>.png``, with characters unsafe in file names replaced."""
    safe = re.sub(r"[^A-Za-z0-9_.-]+", "_", scenario).strip("_") or "scenario"
    return f"field_{safe}_{planner}.png"


def _table(title: str, points: Sequence[CriticalPoint], prefix: str) -> list[str]:
    if not points:
        return [f"{title}: none"]
    lines = [f"{title}: {len(points)}"]
    lines.append(
        f"  {'':4} {'x [m]':>8} {'y [m]':>8} {'U':>11} {'|F|':>9} {'to goal [m]':>11}  kind / cause"
    )
    for k, p in enumerate(points, start=1):
        lines.append(
            f"  {prefix}{k:<3} {p.x:8.3f} {p.y:8.3f} {p.potential:11.4g} {p.force_norm:9.2g} "
            f"{p.goal_distance:11.3f}  {p.kind} / {p.cause}"
        )
    return lines


def _main(args: argparse.Namespace) -> int:
    from iapf.report.figures import field_map  # matplotlib only when this command runs

    if not math.isfinite(args.time) or args.time < 0.0:
        raise IapfError(f"--time must be a finite time >= 0 s, got {args.time}")
    if not math.isfinite(args.resolution) or args.resolution <= 0.0:
        raise IapfError(f"--resolution must be a finite step > 0 m, got {args.resolution}")
    if args.margin is not None and (not math.isfinite(args.margin) or args.margin < 0.0):
        raise IapfError(f"--margin must be a finite distance >= 0 m, got {args.margin}")
    out = check_out(Path(args.out))  # refuses a file; says where the figure went
    scenario = resolve_scenario(args.scenario)
    report = scene_minima(
        scenario, args.planner, t=args.time, resolution=args.resolution, margin=args.margin
    )
    figure = field_map(
        scenario,
        args.planner,
        out / figure_name(scenario.name, args.planner),
        t=args.time,
        minima=report,
    )
    if args.json:
        print(json.dumps({**report.to_dict(), "figure": str(figure)}, indent=2))
        return 0
    print(
        f"{scenario.name} {args.planner} at t = {args.time:g} s: "
        + ("TRAPS: U has local minima other than the goal" if report.traps else "no local minima")
        + f" (goal {report.goal[0]:g}, {report.goal[1]:g}; grid step {report.resolution:g} m)"
    )
    for line in _table("local minima other than the goal", report.minima, "M"):
        print(line)
    for line in _table("stationary points that are not minima", report.stationary, "S"):
        print(line)
    print(f"wrote {figure}")
    return 0
