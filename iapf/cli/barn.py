"""``iapf barn DIR --out OUT``: the BARN benchmark's worlds, every planner on every plant.

DIR is a BARN folder as the challenge ships it (``world_K.world``,
``path_files/path_K.npy``). Writes into OUT the batch store (resumable: run the same
command again after an interruption), the challenge's tables and figure, the worst
worlds animated, ``manifest.json`` (``iapf reproduce OUT`` runs it again) and
``index.html`` (see :mod:`iapf.jobs.barn`). ``--export EXP`` writes each selected
world as a scenario file ``iapf run`` accepts. Examples::

    iapf barn BARN --sample 50 --seed 1 --planners dwa --plants kinematic,bullet --out b50
    iapf barn BARN --worlds 0-9 --export scenarios_barn
"""

from __future__ import annotations

import argparse
import sys

from iapf.batch.barn import export_scenarios
from iapf.cli._common import print_store_job
from iapf.cli._job import Command
from iapf.jobs.barn import BarnOutput, barn_worlds
from iapf.jobs.config import BarnConfig
from iapf.provenance.outdir import OutputError, check_out


def _export(args: argparse.Namespace, config: BarnConfig) -> int | None:
    """``--export``: the worlds as scenario files, before any run (the end without --out)."""
    if args.out is None and args.export is None:
        print("iapf barn: error: give --out DIR (to run) and/or --export DIR", file=sys.stderr)
        return 2
    if args.export is None:
        return None
    try:  # made like every --out: the folder itself, never its missing parents
        check_out(args.export)
    except OutputError as exc:
        raise OutputError("--export" + str(exc).removeprefix("--out")) from None
    written = export_scenarios(barn_worlds(config), args.export, config.robot)
    print(f"exported {len(written)} scenario files to {args.export}")
    return 0 if args.out is None else None


def _show(args: argparse.Namespace, done: BarnOutput) -> int:
    report = done.report
    return print_store_job(
        f"barn: {len(done.worlds)} worlds, {report.total} runs ({report.skipped} already stored, "
        f"{report.failed} failed) in {report.wall_time_s:.0f} s",
        done,
    )


COMMAND = Command("barn", show=_show, before=_export)
register = COMMAND.register
