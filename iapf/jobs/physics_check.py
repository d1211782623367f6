"""Ideal against physics in an evaluation: every pair of plants, judged by one criterion.

For each scenario and planner the evaluation ran on several plants, every pair is
compared: the ideal (kinematic) run against each physics engine, and the engines
against each other (Bullet against MuJoCo), so a disagreement between engines shows
too. Each pair gets the discrete Fréchet distance and the time-aligned RMS error of
its paths, the differences of the paper's metrics, and the verdict of the declared
agreement criterion (:mod:`iapf.analysis.agreement`: same outcome and Fréchet
within :data:`~iapf.analysis.agreement.FRECHET_TOLERANCE_M`).
"""

from __future__ import annotations

import dataclasses
import itertools
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from iapf.analysis.agreement import FRECHET_TOLERANCE_M, Agreement, judge_outcomes
from iapf.analysis.deviation import discrete_frechet, time_aligned_rms
from iapf.batch.summary import IDEAL_PLANT
from iapf.report.markdown import cell
from iapf.sim.loop import RunResult
from iapf.sim.record import RunRecord


@dataclass(frozen=True)
class PairVerdict:
    """Two runs of one scenario and planner on two plants, compared.

    Attributes
    ----------
    label
        The scenario's label in the evaluation.
    reference, other
        The two runs (the reference is the ideal one when the pair has it).
    rms_m
        Time-aligned RMS distance between the two robots [m].
    agreement
        The criterion's verdict, with the Fréchet distance [m] and, when the runs
        disagree, why.
    """

    label: str
    reference: RunRecord
    other: RunRecord
    rms_m: float
    agreement: Agreement

    @property
    def pair(self) -> str:
        """``reference ↔ other`` plant names."""
        return f"{self.reference.plant} ↔ {self.other.plant}"


def judge_evaluation(
    records: Sequence[RunRecord],
    results: Mapping[str, RunResult],
    label: Mapping[str, str],
    tolerance_m: float = FRECHET_TOLERANCE_M,
) -> list[PairVerdict]:
    """Every pair of finished runs that share a scenario and a planner, judged.

    Parameters
    ----------
    records
        The evaluation's runs; those sharing a ``pair_key`` are twins.
    results
        The finished runs with their samples, by run hash.
    label
        Scenario label by run hash.
    tolerance_m
        Largest Fréchet distance of agreeing runs [m].
    """
    twins: dict[str, list[RunRecord]] = {}
    for record in records:
        if record.done and record.run_hash in results:
            twins.setdefault(record.pair_key, []).append(record)
    verdicts = []
    for group in twins.values():
        # The ideal run first, then the engines in the evaluation's order.
        group.sort(key=lambda r: r.plant != IDEAL_PLANT)
        for a, b in itertools.combinations(group, 2):
            verdicts.append(_judge(label[a.run_hash], a, b, results, tolerance_m))
    # Per scenario and planner: the ideal pairs first, then engine against engine.
    verdicts.sort(
        key=lambda v: (v.label, v.reference.planner, v.reference.plant != IDEAL_PLANT, v.pair)
    )
    return verdicts


def _judge(
    label: str,
    a: RunRecord,
    b: RunRecord,
    results: Mapping[str, RunResult],
    tolerance_m: float,
) -> PairVerdict:
    """One pair judged; an ideal pair reuses the deviation the store already holds."""
    stored = a.plant == IDEAL_PLANT and math.isfinite(b.frechet_to_ideal_m)
    if stored:
        frechet, rms = b.frechet_to_ideal_m, b.rms_to_ideal_m
    else:
        ta, tb = results[a.run_hash].trajectory, results[b.run_hash].trajectory
        frechet = discrete_frechet(ta.xy, tb.xy)
        rms = time_aligned_rms(ta.t, ta.xy, tb.t, tb.xy)
    verdict = judge_outcomes((a.plant, a.reason), (b.plant, b.reason), frechet, tolerance_m)
    return PairVerdict(label, a, b, rms, verdict)


def with_verdicts(records: Sequence[RunRecord], verdicts: Sequence[PairVerdict]) -> list[RunRecord]:
    """``records`` with ``agrees`` and ``agreement`` added to each physics run's extras:
    the verdict against its ideal twin (runs without one are left as they are)."""
    against_ideal = {
        v.other.run_hash: v.agreement for v in verdicts if v.reference.plant == IDEAL_PLANT
    }
    out = []
    for record in records:
        found = against_ideal.get(record.run_hash)
        if found is None:
            out.append(record)
            continue
        extras = dict(record.extras) | {"agrees": found.agrees, "agreement": found.reason}
        out.append(dataclasses.replace(record, extras=tuple(sorted(extras.items()))))
    return out


def _pair(a: float, b: float, digits: int = 2) -> str:
    """``a | b`` for a Markdown cell ("-" for NaN)."""
    cells = ["-" if math.isnan(v) else f"{v:.{digits}f}" for v in (a, b)]
    return f"{cells[0]} \\| {cells[1]}"


def ideal_vs_physics_markdown(
    verdicts: Sequence[PairVerdict], tolerance_m: float = FRECHET_TOLERANCE_M
) -> str:
    """Every judged pair per metric, its deviation and verdict, then the disagreements."""
    lines = [
        "# Ideal (kinematic) against physics, and engine against engine",
        "",
        "Each metric cell: `first | second` of the pair. Fréchet: discrete Fréchet distance",
        "between the two paths; RMS: time-aligned RMS position error. Distances in metres,",
        "times in seconds. Agreement criterion: the same outcome and a Fréchet distance of",
        f"at most {tolerance_m:g} m (`iapf/analysis/agreement.py`).",
        "",
        "| scenario | planner | pair | outcome | D_trav | E_rg | D_min | time to goal "
        "| Fréchet | RMS | agrees |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for v in verdicts:
        a, b = v.reference, v.other
        ma, mb = a.metrics, b.metrics
        assert ma is not None  # pairs are of finished runs
        assert mb is not None
        lines.append(
            f"| {cell(v.label)} | {cell(a.planner)} | {v.pair} | {a.reason} \\| {b.reason} "
            f"| {_pair(ma.d_trav_m, mb.d_trav_m)} | {_pair(ma.e_rg_m, mb.e_rg_m, 3)} "
            f"| {_pair(ma.d_min_m, mb.d_min_m)} "
            f"| {_pair(ma.time_to_goal_s, mb.time_to_goal_s, 1)} "
            f"| {v.agreement.frechet_m:.3f} | {v.rms_m:.3f} "
            f"| {'agrees' if v.agreement.agrees else 'differs'} |"
        )
    differing = [v for v in verdicts if not v.agreement.agrees]
    lines += ["", f"## Pairs that disagree ({len(differing)} of {len(verdicts)})", ""]
    lines += [
        f"- {v.label} {v.reference.planner} {v.pair}: {v.agreement.reason}" for v in differing
    ]
    if not differing:
        lines.append("None.")
    return "\n".join(lines) + "\n"
