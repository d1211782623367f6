"""Ideal against physics in an evaluation: every pair of plants, judged by one verdict.

For each scenario and planner the evaluation ran on several plants, every pair is
compared: the ideal (kinematic) run against each physics engine, and the engines
against each other (Bullet against MuJoCo), so a disagreement between engines shows
too. Each pair gets the discrete Fréchet distance and the time-aligned RMS error of
its paths, the differences of the paper's metrics, and the agreement verdict
(:mod:`iapf.analysis.agreement`: outcome, path and timing, ties apart), judged by
the batch engine's :class:`~iapf.batch.verdicts.TwinJudge` as every job judges. The page
of the pairs is written by :mod:`iapf.report.physics_check`.
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping, Sequence

from iapf.batch.summary import IDEAL_PLANT
from iapf.batch.verdicts import TwinJudge, with_verdict_columns
from iapf.report.physics_check import PairVerdict
from iapf.sim.record import RunRecord


def judge_evaluation(
    judge: TwinJudge, records: Sequence[RunRecord], label: Mapping[str, str]
) -> list[PairVerdict]:
    """Every pair of done runs that share a scenario and a planner, judged.

    Parameters
    ----------
    judge
        The evaluation's judge (its store, runs and tolerances).
    records
        The evaluation's runs; those sharing a ``pair_key`` are twins.
    label
        Scenario label by run hash.
    """
    twins: dict[str, list[RunRecord]] = {}
    for record in records:
        if record.done:
            twins.setdefault(record.pair_key, []).append(record)
    verdicts = []
    for group in twins.values():
        # The ideal run first, then the engines in the evaluation's order.
        group.sort(key=lambda r: r.plant != IDEAL_PLANT)
        for a, b in itertools.combinations(group, 2):
            verdicts.append(PairVerdict(label[a.run_hash], a, b, judge.judge(a, b)))
    # Per scenario and planner: the ideal pairs first, then engine against engine.
    verdicts.sort(
        key=lambda v: (v.label, v.reference.planner, v.reference.plant != IDEAL_PLANT, v.pair)
    )
    return verdicts


def with_verdicts(records: Sequence[RunRecord], verdicts: Sequence[PairVerdict]) -> list[RunRecord]:
    """``records`` with the verdict columns added to each physics run's extras: the
    verdict against its ideal twin (runs without one are left as they are)."""
    against_ideal = {
        v.other.run_hash: v.agreement for v in verdicts if v.reference.plant == IDEAL_PLANT
    }
    return with_verdict_columns(records, against_ideal)
