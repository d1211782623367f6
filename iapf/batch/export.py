"""Exports of a finished batch: ``runs.csv``, ``summary.csv`` and ``figures/``."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from concurrent.futures import Executor
from dataclasses import dataclass
from pathlib import Path
from types import MappingProxyType

from iapf.analysis.agreement import Agreement
from iapf.batch.figures import write_figures
from iapf.batch.spec import RunSpec
from iapf.batch.store import RunStore
from iapf.batch.summary import GroupSummary, fill_deviations, summarize, write_summary_csv
from iapf.batch.verdicts import TwinJudge, with_verdict_columns
from iapf.core.outfile import output_dir
from iapf.sim.record import batch_columns, write_runs_csv


@dataclass(frozen=True)
class Exported:
    """What :func:`export_batch` wrote and computed.

    Attributes
    ----------
    runs_csv, summary_csv
        The two tables.
    figures
        Figure files.
    summaries
        The rows of ``summary.csv``.
    deviations
        Ideal-vs-physics pairs newly computed.
    verdicts
        The agreement verdict of every judged physics run, by run hash.
    """

    runs_csv: Path
    summary_csv: Path
    figures: tuple[Path, ...]
    summaries: tuple[GroupSummary, ...]
    deviations: int
    verdicts: Mapping[str, Agreement]


def export_batch(
    store: RunStore,
    specs: Sequence[RunSpec],
    out: Path,
    executor: Executor | None = None,
    *,
    figures: bool = True,
) -> Exported:
    """Fill in deviations, then write the tables (and figures) of the runs of ``specs``.

    Only the batch's own runs are exported, even when the store holds others. Each
    physics run with an ideal twin carries the agreement verdict's columns
    (:mod:`iapf.batch.verdicts`).
    """
    hashes = [s.run_hash for s in specs]
    pairs = fill_deviations(store, hashes, executor)
    stored = store.records(hashes)
    verdicts = TwinJudge(store, specs, stored).against_ideal(stored)
    records = with_verdict_columns(stored, verdicts)
    summaries = summarize(stored, {h: v.agreement for h, v in verdicts.items()})
    runs_csv, summary_csv = out / "runs.csv", out / "summary.csv"
    write_runs_csv(runs_csv, records, batch_columns(records))
    write_summary_csv(summary_csv, summaries)
    made = write_figures(stored, output_dir(out, "figures")) if figures else []
    return Exported(
        runs_csv, summary_csv, tuple(made), tuple(summaries), pairs, MappingProxyType(verdicts)
    )
