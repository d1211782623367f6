"""The one run function every executor calls: it builds the plant inside the worker.

:func:`execute` is a top-level function of picklable arguments, so a spawn-context
process pool and a Dask cluster run exactly the same code. The plant (and with it the
bullet plant's PyBullet client) is created inside the calling process and closed
before returning, so a worker process holds at most one physics client at a time and
none outlives its run.
"""

from __future__ import annotations

import ctypes
import dataclasses
import logging
import os
import socket
import time
import traceback
from dataclasses import dataclass
from typing import Any

from iapf.batch.npz import encode_trajectory
from iapf.batch.spec import Fault, RunSpec
from iapf.sim.loop import simulate
from iapf.sim.metrics import Metrics
from iapf.sim.record import RunRecord
from iapf.sim.registry import make_plant

_LOG = logging.getLogger(__name__)


@dataclass(frozen=True)
class RunOutcome:
    """What a worker sends back for one run: its record and its samples.

    Attributes
    ----------
    record
        The run's :class:`~iapf.sim.record.RunRecord`: who it is (from its
        :class:`RunSpec`), how it ended (``status``, ``reason``, ``message``, or the
        ``error`` of a failure), its metrics, wall time inside the worker, the worker's
        ``host:pid`` and its further named values. The store adds where it keeps the
        samples and when it recorded the run.
    npz
        The samples, encoded by :func:`iapf.batch.npz.encode_trajectory`; None when
        failed.
    """

    record: RunRecord
    npz: bytes | None = None


def spec_record(
    spec: RunSpec,
    *,
    reason: str = "",
    message: str = "",
    metrics: Metrics | None = None,
    wall_time_s: float = 0.0,
    **fields: Any,
) -> RunRecord:
    """The record of a run of ``spec``: its identity from the spec, the rest ``fields``."""
    return RunRecord(
        reason=reason,
        message=message,
        metrics=metrics,
        wall_time_s=wall_time_s,
        **spec_identity(spec),
        **fields,
    )


def spec_identity(spec: RunSpec) -> dict[str, Any]:
    """The fields of a run's record that its spec decides (names, hashes, scene)."""
    return {
        "scenario": spec.scenario.name,
        "planner": spec.planner,
        "plant": spec.plant,
        "run_hash": spec.run_hash,
        "pair_key": spec.pair_key,
        "seed": spec.seed,
        "n_obstacles": len(spec.scenario.obstacles),
        "n_moving": sum(o.moving for o in spec.scenario.obstacles),
        "sensing": spec.scenario.sensing,
        "overrides": spec.overrides,
    }


def worker_id() -> str:
    """``host:pid`` of this process."""
    return f"{socket.gethostname()}:{os.getpid()}"


def _inject(fault: Fault) -> None:
    if fault is Fault.RAISE:
        raise RuntimeError("injected fault: this run raises on purpose")
    if fault is Fault.ABORT:
        os.abort()
    if fault is Fault.SEGFAULT:
        ctypes.string_at(0)  # reads address 0: SIGSEGV


def failed_outcome(
    spec: RunSpec, error: str, wall_time_s: float = 0.0, worker: str = ""
) -> RunOutcome:
    """A ``failed`` outcome for ``spec`` with ``error`` as its text."""
    return RunOutcome(
        spec_record(spec, wall_time_s=wall_time_s, status="failed", error=error, worker=worker)
    )


def describe_exception(exc: BaseException) -> str:
    """``Type: message`` then the innermost traceback frames (at most ~1.5 kB of them)."""
    tail = "".join(traceback.format_tb(exc.__traceback__)[-3:]).rstrip()
    head = f"{type(exc).__name__}: {exc}"
    return f"{head}\n{tail[-1500:]}" if tail else head


def execute(spec: RunSpec) -> RunOutcome:
    """Run one description to its end; never raises for a failure inside the run.

    An exception during the run becomes a ``failed`` outcome carrying its text; a
    process death (segfault, abort, out of memory) cannot be caught here and is
    recorded by the batch runner instead.
    """
    started = time.perf_counter()
    who = worker_id()
    try:
        if spec.fault is not None:
            _inject(spec.fault)
        plant = make_plant(spec.plant)
        try:
            result = simulate(spec.scenario, spec.planner, plant)
        finally:
            plant.close()
    except Exception as exc:
        _LOG.warning("run %s failed: %s", spec.label, exc)
        elapsed = time.perf_counter() - started
        return failed_outcome(spec, describe_exception(exc), elapsed, who)
    npz = encode_trajectory(result.trajectory)
    record = dataclasses.replace(
        result.record, **spec_identity(spec), wall_time_s=time.perf_counter() - started, worker=who
    )
    return RunOutcome(record, npz)


def execute_chunk(specs: tuple[RunSpec, ...]) -> list[RunOutcome]:
    """:func:`execute` on each of ``specs``, in order (one task, several runs)."""
    return [execute(spec) for spec in specs]
