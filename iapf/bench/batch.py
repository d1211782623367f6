"""Throughput of the batch layer: process pool speedup, Dask against the pool.

Every figure is a ratio of two wall times measured in the same process on the same
batch, so a machine shared with other work biases both sides alike. Pools are warmed
up (every worker started and its imports done) before the clock starts: the figures
are about running runs, not about starting interpreters.
"""

from __future__ import annotations

import math
import tempfile
import time
from collections.abc import Sequence
from concurrent.futures import Executor, wait
from pathlib import Path
from typing import Any

from iapf.batch.errors import SchedulerError
from iapf.batch.executors import ExecutorFactory, ProcessPoolFactory
from iapf.batch.runner import BatchReport, run_batch
from iapf.batch.scenes import SceneConfig, generate_scenes
from iapf.batch.spec import RunSpec
from iapf.batch.store import RunStore
from iapf.batch.sweep import expand


def kinematic_batch(n_runs: int, seed: int = 0, time_limit: float = 60.0) -> list[RunSpec]:
    """``n_runs`` kinematic runs: random scenes of ``seed`` × (tapf, iapf), cut to length."""
    scenes = generate_scenes(SceneConfig(time_limit=time_limit), (n_runs + 1) // 2, seed)
    specs = expand([(s, seed) for s in scenes], ("tapf", "iapf"), ("kinematic",))
    return specs[:n_runs]


def _nap(seconds: float) -> float:
    time.sleep(seconds)
    return seconds


def warm_up(executor: Executor, workers: int, specs: Sequence[RunSpec]) -> None:
    """Start every worker and run one short run on each (imports done, caches warm)."""
    naps = [executor.submit(_nap, 0.5) for _ in range(workers)]
    wait(naps)
    from iapf.batch.worker import execute

    wait([executor.submit(execute, specs[k % len(specs)]) for k in range(workers)])


class _WarmFactory:
    """Hands out one already-warm executor first, then fresh ones from ``base``."""

    def __init__(self, base: ExecutorFactory, first: Executor) -> None:
        self._base = base
        self._first: Executor | None = first
        self.parallelism = base.parallelism
        self.window = base.window
        self.chunk = base.chunk
        self.kind = base.kind
        self.run_timeout = base.run_timeout
        self.enforces_timeout = base.enforces_timeout

    def new(self) -> Executor:
        if self._first is not None:
            first, self._first = self._first, None
            return first
        return self._base.new()

    def close(self) -> None:
        self._base.close()


def time_batch(factory: ExecutorFactory, specs: Sequence[RunSpec]) -> tuple[float, BatchReport]:
    """Wall time [s] of the full batch path (executor, store, trajectory files) on a warm pool.

    The store is a fresh temporary folder, removed afterwards.
    """
    executor = factory.new()
    warm_up(executor, factory.parallelism, specs)
    warm = _WarmFactory(factory, executor)
    with tempfile.TemporaryDirectory(prefix="iapf-bench-") as tmp, RunStore(Path(tmp)) as store:
        started = time.perf_counter()
        report = run_batch(specs, store, warm)
        elapsed = time.perf_counter() - started
    if report.done != len(specs):
        raise RuntimeError(f"benchmark batch incomplete: {report}")
    return elapsed, report


def process_pool_speedup(
    n_runs: int = 120, seed: int = 0, workers: int = 2, repeats: int = 3
) -> float:
    """Wall time of a kinematic batch on 1 worker over its time on ``workers`` workers.

    The ``process_pool_speedup_2_workers`` figure of ``iapf bench``. Both sides run
    the same ``n_runs`` runs (:func:`kinematic_batch`) on a warm pool, alternately,
    ``repeats`` times; the best time of each side is kept, which filters out bursts
    of other load on a shared machine. The ideal is ``workers``.
    """
    specs = kinematic_batch(n_runs, seed)
    one, many = math.inf, math.inf
    for _ in range(repeats):
        one = min(one, time_batch(ProcessPoolFactory(1), specs)[0])
        many = min(many, time_batch(ProcessPoolFactory(workers), specs)[0])
    return one / many


def dask_over_pool(
    n_runs: int = 120, seed: int = 0, workers: int = 2, repeats: int = 3, chunk: int = 4
) -> tuple[float, float]:
    """Wall times [s] of one kinematic batch on a Dask ``LocalCluster`` and on the pool.

    The cluster has ``workers`` single-threaded worker processes on loopback, like
    the pool; both are warm when the clock starts. The two sides alternate
    ``repeats`` times and the best time of each is kept; ``chunk`` is the Dask
    factory's runs per task. Returns (dask, pool).

    Raises
    ------
    SchedulerError
        Dask distributed is not installed.
    """
    from iapf.batch.executors import DaskFactory

    try:
        import distributed
    except ImportError:
        raise SchedulerError("the Dask comparison needs iapf[cluster]") from None
    specs = kinematic_batch(n_runs, seed)
    cluster_cls: Any = distributed.LocalCluster
    cluster = cluster_cls(
        n_workers=workers,
        threads_per_worker=1,
        processes=True,
        host="127.0.0.1",
        dashboard_address=None,
    )
    dask, pool = math.inf, math.inf
    try:
        factory = DaskFactory(str(cluster.scheduler_address), chunk=chunk)
        try:
            for _ in range(repeats):
                pool = min(pool, time_batch(ProcessPoolFactory(workers), specs)[0])
                dask = min(dask, time_batch(factory, specs)[0])
        finally:
            factory.close()
    finally:
        cluster.close()
    return dask, pool
