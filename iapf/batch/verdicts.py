"""The agreement verdict of stored runs: every physics run judged against its ideal twin.

Every job that runs physics beside the ideal plant (``batch``, ``study``, ``envelope``,
``evaluate``) judges its pairs here, with the one verdict of
:func:`iapf.analysis.agreement.judge`, and writes the same columns on each physics
run with an ideal twin: ``agrees``, ``agreement`` (``agrees``, ``tie`` or the failed
parts) and ``agreement_why`` (the figures). A pair that would disagree is first
checked for a tie (:func:`iapf.analysis.ties.tie_probe`), once per scene and planner.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterable, Sequence

import numpy as np
from numpy.typing import NDArray

from iapf.analysis.agreement import TOLERANCES, Agreement, Branches, Judged, Tolerances, judge
from iapf.analysis.ties import tie_probe
from iapf.batch.spec import RunSpec
from iapf.batch.store import RunStore
from iapf.batch.summary import IDEAL_PLANT
from iapf.sim.record import RunRecord

#: The columns the verdict adds to each judged physics run.
VERDICT_COLUMNS = ("agrees", "agreement", "agreement_why")


class TwinJudge:
    """Judges pairs of stored runs of one job; probes each scene's ideal for a tie once.

    Parameters
    ----------
    store
        The job's run store (samples are read from it when a pair needs them).
    specs
        The job's runs (the tie probe reruns a spec's scenario and planner).
    records
        The job's stored runs; the done ideal ones are the twins.
    tolerances
        The verdict's tolerances.
    """

    def __init__(
        self,
        store: RunStore,
        specs: Iterable[RunSpec],
        records: Iterable[RunRecord],
        tolerances: Tolerances = TOLERANCES,
    ) -> None:
        self._store = store
        self._spec = {s.run_hash: s for s in specs}
        self._ideal = {r.pair_key: r for r in records if r.plant == IDEAL_PLANT and r.done}
        self._ties: dict[str, Branches] = {}
        self._samples: dict[str, dict[str, NDArray[np.float64]]] = {}
        self.tolerances = tolerances

    def ideal_of(self, record: RunRecord) -> RunRecord | None:
        """The done ideal twin of ``record`` (None if there is none, or it is ideal)."""
        if record.plant == IDEAL_PLANT:
            return None
        return self._ideal.get(record.pair_key)

    def judge(self, a: RunRecord, b: RunRecord) -> Agreement:
        """The verdict on two done runs of the same scene and planner (``a`` the reference)."""
        stored: tuple[float, float] | None = None  # the deviation the store holds
        if a.plant == IDEAL_PLANT and b.pair_key == a.pair_key:
            known = (b.frechet_to_ideal_m, b.rms_to_ideal_m)
            stored = known if all(math.isfinite(v) for v in known) else None
        if stored is not None:
            first = judge(
                Judged.of_record(a),
                Judged.of_record(b),
                deviation=stored,
                tolerances=self.tolerances,
            )
            if first.agrees:
                return first
        # A pair that would disagree is judged on its samples, its ties probed.
        ja, jb = Judged.of_record(a, self._load(a)), Judged.of_record(b, self._load(b))
        return judge(
            ja, jb, deviation=stored, probe=lambda: self._tie(b), tolerances=self.tolerances
        )

    def _load(self, record: RunRecord) -> dict[str, NDArray[np.float64]]:
        if record.run_hash not in self._samples:
            samples = self._store.load_trajectory(record.run_hash)
            self._samples[record.run_hash] = {k: samples[k] for k in ("t", "x", "y")}
        return self._samples[record.run_hash]

    def _tie(self, record: RunRecord) -> Branches:
        """The branches of the ideal twin of ``record``'s scene and planner."""
        key = record.pair_key
        if key not in self._ties:
            ideal = self._ideal.get(key)
            spec = self._spec.get(record.run_hash)
            if ideal is None or spec is None:
                self._ties[key] = Branches()
            else:
                judged = Judged.of_record(ideal, self._load(ideal))
                self._ties[key] = tie_probe(spec.scenario, spec.planner, judged)
        return self._ties[key]

    def against_ideal(self, records: Sequence[RunRecord]) -> dict[str, Agreement]:
        """The verdict of every done physics run of ``records`` with an ideal twin, by hash."""
        verdicts = {}
        for record in records:
            ideal = self.ideal_of(record)
            if ideal is not None and record.done:
                verdicts[record.run_hash] = self.judge(ideal, record)
        return verdicts


def with_verdict_columns(
    records: Sequence[RunRecord], verdicts: dict[str, Agreement]
) -> list[RunRecord]:
    """``records`` with the verdict columns (:data:`VERDICT_COLUMNS`) added to the
    extras of each run that has a verdict; the others are left as they are."""
    out = []
    for record in records:
        found = verdicts.get(record.run_hash)
        if found is None:
            out.append(record)
            continue
        extras = dict(record.extras) | found.columns()
        out.append(dataclasses.replace(record, extras=tuple(sorted(extras.items()))))
    return out
