"""``iapf run SCENARIO --planner P --plant K --out DIR``: one run, written to DIR."""

from __future__ import annotations

import argparse

from iapf.cli._job import Command
from iapf.core.text import visible
from iapf.jobs.run import RunOutput


def _show(args: argparse.Namespace, done: RunOutput) -> int:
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


COMMAND = Command("run", show=_show)
register = COMMAND.register
