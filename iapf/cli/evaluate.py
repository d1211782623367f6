"""``iapf evaluate --out DIR``: EN1-EN6 x planners x plants, with tables and figures."""

from __future__ import annotations

import argparse

from iapf.cli._job import Command
from iapf.jobs.evaluate import Evaluation


def _show(args: argparse.Namespace, ev: Evaluation) -> int:
    reached = sum(r.reason == "reached" for r in ev.records)
    print(
        f"{len(ev.records)} runs ({ev.skipped} already stored), {reached} reached the goal, "
        f"{ev.failed} failed; wrote {len(ev.files)} files to {args.out}"
    )
    print(f"report: {ev.index}")
    return 1 if ev.failed else 0


COMMAND = Command("evaluate", show=_show)
register = COMMAND.register
