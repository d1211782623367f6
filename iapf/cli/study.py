"""``iapf study --out DIR``: the robustness study (random scenes, every planner, both plants).

Writes into DIR the batch store (resumable: run the same command again after an
interruption), ``runs.csv`` and ``summary.csv`` of the batch engine, the study's own
``study.csv``, ``study_by_count.csv``, ``study.md`` and ``success_vs_obstacles.png``
(see :mod:`iapf.batch.study`), and ``manifest.json``, so ``iapf reproduce DIR`` can run
it again.
"""

from __future__ import annotations

import argparse

from iapf.cli._common import print_store_job
from iapf.cli._job import Command
from iapf.jobs.study import StudyOutput


def _show(args: argparse.Namespace, done: StudyOutput) -> int:
    report = done.report
    return print_store_job(
        f"study: {done.scenes} scenes, {report.total} runs ({report.skipped} already stored, "
        f"{report.failed} failed) in {report.wall_time_s:.0f} s",
        done,
    )


COMMAND = Command("study", show=_show, description=__doc__)
register = COMMAND.register
