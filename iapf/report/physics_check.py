"""The ideal-against-physics page of an evaluation: every judged pair of plants.

Each pair (:class:`PairVerdict`: the ideal run against each physics engine, and the
engines against each other) is one row of metrics, its distances and its verdict
(:mod:`iapf.analysis.agreement`); the disagreements and, apart from them, the ties
are listed below the table (:func:`ideal_vs_physics_markdown`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

from iapf.analysis.agreement import TOLERANCES, Agreement, Tolerances, stress_note, verdict_rule
from iapf.report.markdown import cell
from iapf.sim.record import RunRecord
from iapf.sim.registry import IDEAL_PLANT


@dataclass(frozen=True)
class PairVerdict:
    """Two runs of one scenario and planner on two plants, compared.

    Attributes
    ----------
    label
        The scenario's label in the evaluation.
    reference, other
        The two runs (the reference is the ideal one when the pair has it).
    agreement
        The verdict, with the Fréchet and RMS distances [m] and, when the runs do
        not agree, why.
    """

    label: str
    reference: RunRecord
    other: RunRecord
    agreement: Agreement

    @property
    def pair(self) -> str:
        """``reference ↔ other`` plant names."""
        return f"{self.reference.plant} ↔ {self.other.plant}"

    @property
    def rms_m(self) -> float:
        """Time-aligned RMS distance between the two robots [m]."""
        return self.agreement.rms_m


def _pair(a: float, b: float, digits: int = 2) -> str:
    """``a | b`` for a Markdown cell ("-" for NaN)."""
    cells = ["-" if math.isnan(v) else f"{v:.{digits}f}" for v in (a, b)]
    return f"{cells[0]} \\| {cells[1]}"


def ideal_vs_physics_markdown(
    verdicts: Sequence[PairVerdict], tolerances: Tolerances = TOLERANCES
) -> str:
    """Every judged pair per metric, its deviation and verdict, then the disagreements
    and, apart from them, the ties."""
    lines = [
        "# Ideal (kinematic) against physics, and engine against engine",
        "",
        "Each metric cell: `first | second` of the pair. Fréchet: discrete Fréchet distance",
        "between the two paths; RMS: time-aligned RMS position error. Distances in metres,",
        "times in seconds. " + verdict_rule(tolerances),
        "",
        "| scenario | planner | pair | outcome | D_trav | E_rg | D_min | time to goal "
        "| Fréchet | RMS | verdict |",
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
            f"| {v.agreement.agreement} |"
        )
    figures = [
        {k: float(x) for k, x in r.extras if isinstance(x, int | float) and not isinstance(x, bool)}
        for v in verdicts
        for r in (v.reference, v.other)
        if r.plant != IDEAL_PLANT
    ]
    note = stress_note(figures)
    if note:
        lines += ["", note]
    differing = [v for v in verdicts if v.agreement.disagrees]
    ties = [v for v in verdicts if v.agreement.tie]
    lines += ["", f"## Pairs that disagree ({len(differing)} of {len(verdicts)})", ""]
    lines += [
        f"- {v.label} {v.reference.planner} {v.pair}: {v.agreement.reason}" for v in differing
    ]
    if not differing:
        lines.append("None.")
    lines += ["", f"## Ties: the ideal run is bistable ({len(ties)} of {len(verdicts)})", ""]
    lines += [f"- {v.label} {v.reference.planner} {v.pair}: {v.agreement.reason}" for v in ties]
    if not ties:
        lines.append("None.")
    return "\n".join(lines) + "\n"
