"""``iapf envelope --out DIR``: where the kinematic result holds under physics.

Writes into DIR the run store (``DIR/store``, resumable: run the same command again
after an interruption), ``envelope.csv``, ``envelope.md``, one heatmap per planner and
``manifest.json``, so ``iapf reproduce DIR`` can run it again.
"""

from __future__ import annotations

import argparse

from iapf.cli._job import Command
from iapf.jobs.envelope import EnvelopeOutput


def _show(args: argparse.Namespace, done: EnvelopeOutput) -> int:
    ideal = [c for c in done.cells if c.reference == "kinematic"]
    print(
        f"{sum(c.agrees for c in ideal)} of {len(ideal)} physics runs agree with their "
        f"ideal run; wrote {', '.join(str(p) for p in done.files.values())}"
    )
    return 0


COMMAND = Command("envelope", show=_show)
register = COMMAND.register
