"""A run that raises and workers that die: the batch finishes and the store says why."""

from __future__ import annotations

from pathlib import Path

import pytest

from iapf.batch import Fault, ProcessPoolFactory, RunSpec, RunStore, run_batch
from iapf.batch.runner import DIED
from iapf.bench.batch import kinematic_batch


@pytest.mark.slow
def test_raise_segfault_and_abort_are_recorded_and_the_batch_goes_on(tmp_path: Path) -> None:
    good = kinematic_batch(8, seed=5, time_limit=3.0)
    scene = good[0].scenario
    faults = {f: RunSpec(scene, "iapf", "kinematic", seed=99, fault=f) for f in Fault}
    batch = [*good[:3], faults[Fault.SEGFAULT], *good[3:6], faults[Fault.RAISE]]
    batch += [faults[Fault.ABORT], *good[6:]]
    with RunStore(tmp_path) as store:
        report = run_batch(batch, store, ProcessPoolFactory(2))
        records = {r.run_hash: r for r in store.records()}
    assert report.total == len(batch) == len(records)
    assert report.done == len(good)
    assert report.failed == 3
    assert set(report.died) == {faults[Fault.SEGFAULT].run_hash, faults[Fault.ABORT].run_hash}
    assert report.pool_restarts >= 2
    for spec in good:
        assert records[spec.run_hash].status == "done"
    for fault in (Fault.SEGFAULT, Fault.ABORT):
        died = records[faults[fault].run_hash]
        assert died.status == "failed"
        assert died.error.startswith(DIED)
    raised = records[faults[Fault.RAISE].run_hash]
    assert raised.status == "failed"
    assert raised.error.startswith("RuntimeError: injected fault")


@pytest.mark.slow
def test_a_lone_segfault_is_blamed_directly(tmp_path: Path) -> None:
    scene = kinematic_batch(1, seed=5, time_limit=3.0)[0].scenario
    crash = RunSpec(scene, "tapf", "kinematic", fault=Fault.SEGFAULT)
    with RunStore(tmp_path) as store:
        report = run_batch([crash], store, ProcessPoolFactory(1))
        (record,) = store.records()
    assert report.died == (crash.run_hash,)
    assert report.pool_restarts == 1
    assert record.status == "failed"
    assert DIED in record.error
