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

from iapf.batch import GroupSummary
from iapf.cli._job import Command
from iapf.jobs.batch import BatchOutput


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


def _show(args: argparse.Namespace, done: BatchOutput) -> int:
    report, exported = done.report, done.exported
    print(
        f"{report.total} runs: {report.done} done and {report.failed} failed now, "
        f"{report.skipped} already stored ({done.executor}, {report.wall_time_s:.1f} s)"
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


COMMAND = Command("batch", show=_show, description=__doc__)
register = COMMAND.register
