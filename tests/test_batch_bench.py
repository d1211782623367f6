"""The batch benchmark's parts run end to end (its figures are measured by ``iapf bench``)."""

from __future__ import annotations

import pytest

from iapf.batch import Fault, ProcessPoolFactory, RunSpec
from iapf.bench.batch import kinematic_batch, time_batch


def test_kinematic_batch_is_kinematic_and_sized() -> None:
    specs = kinematic_batch(5, seed=1, time_limit=2.0)
    assert len(specs) == 5
    assert {s.plant for s in specs} == {"kinematic"}
    assert {s.planner for s in specs} == {"tapf", "iapf"}


@pytest.mark.slow
def test_a_batch_is_timed_only_when_every_run_finished() -> None:
    specs = kinematic_batch(3, seed=1, time_limit=2.0)
    _, report = time_batch(ProcessPoolFactory(1), specs)
    assert (report.done, report.failed) == (len(specs), 0)
    broken = RunSpec(specs[0].scenario, "iapf", "kinematic", seed=99, fault=Fault.RAISE)
    with pytest.raises(RuntimeError, match="incomplete"):
        time_batch(ProcessPoolFactory(1), [*specs, broken])
