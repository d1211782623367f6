"""The run time limit and worker-death blame, with real processes and real runs.

- a run past ``run_timeout`` is recorded as failed with the reason, on the local
  pool (its worker killed and replaced), in the serial executor (interrupted) and
  on a Dask cluster (the runner stops waiting), and the batch goes on;
- killing an idle worker fails no run, and the pool replaces it;
- a Dask scheduler without workers is refused within ``--scheduler-timeout``.
"""

from __future__ import annotations

import os
import signal
import time
from collections.abc import Iterator
from pathlib import Path

import pytest

from iapf.batch import ProcessPoolFactory, RunSpec, RunStore, SerialFactory, run_batch
from iapf.batch.errors import BatchError, SchedulerError
from iapf.batch.executors import DaskFactory, ExecutorFactory, make_factory
from iapf.batch.options import max_workers
from iapf.batch.pool import PoolBrokenError, TaskTimeoutError, WorkerDiedError, WorkerPool
from iapf.batch.runner import TIMED_OUT
from iapf.bench.batch import kinematic_batch
from iapf.sim.record import RunRecord
from iapf.world.scenario import scenario_from_mapping


def _long_run() -> RunSpec:
    """A kinematic run of the most control steps allowed: several seconds here."""
    scenario = scenario_from_mapping(
        {
            "name": "far",
            "start": {"x": 0.0, "y": 0.0},
            "goal": {"x": 4000.0, "y": 0.0},  # 8000 s away at v_max: it times out
            "simulation": {"dt": 0.01, "time_limit": 5000.0, "stuck_window": 3600.0},
            "physics": {"physics_dt": 0.01},
        }
    )
    return RunSpec(scenario, "tapf", "kinematic")


@pytest.fixture(scope="module")
def quick() -> list[RunSpec]:
    return kinematic_batch(2, seed=9, time_limit=2.0)


def _timed_batch(factory: ExecutorFactory, batch: list[RunSpec], root: Path) -> None:
    with RunStore(root) as store:
        started = time.monotonic()
        report = run_batch(batch, store, factory)
        elapsed = time.monotonic() - started
        records = {r.run_hash: r for r in store.records()}
    long = batch[0]
    assert report.timed_out == (long.run_hash,)
    assert records[long.run_hash].status == "failed"
    assert records[long.run_hash].error.startswith(TIMED_OUT)
    assert all(records[s.run_hash].status == "done" for s in batch[1:])
    assert elapsed < 30  # not the full run


@pytest.mark.slow
def test_a_run_past_the_time_limit_fails_and_the_pool_goes_on(
    tmp_path: Path, quick: list[RunSpec]
) -> None:
    _timed_batch(ProcessPoolFactory(1, run_timeout=1.0), [_long_run(), *quick], tmp_path)


def test_a_serial_run_past_the_time_limit_fails_and_the_batch_goes_on(
    tmp_path: Path, quick: list[RunSpec]
) -> None:
    _timed_batch(SerialFactory(run_timeout=0.5), [_long_run(), *quick], tmp_path)


@pytest.mark.slow
def test_without_a_limit_the_long_run_completes(tmp_path: Path) -> None:
    # the same run ends normally when nothing stops it: the limit is what failed it
    with RunStore(tmp_path) as store:
        report = run_batch([_long_run()], store, SerialFactory())
    assert (report.done, report.timed_out) == (1, ())


@pytest.mark.slow
def test_killing_an_idle_worker_fails_no_run(tmp_path: Path, quick: list[RunSpec]) -> None:
    long = _long_run()
    killed: list[int] = []

    def kill_idle_worker(spec: RunSpec, record: RunRecord) -> None:
        if spec.run_hash != long.run_hash and not killed:
            pid = int(record.worker.rsplit(":", 1)[1])  # the worker that just finished
            os.kill(pid, signal.SIGKILL)
            killed.append(pid)

    with RunStore(tmp_path) as store:
        report = run_batch(
            [long, quick[0]], store, ProcessPoolFactory(2), on_record=kill_idle_worker
        )
        records = store.records()
    assert killed
    (long_record,) = [r for r in records if r.run_hash == long.run_hash]
    assert not long_record.worker.endswith(f":{killed[0]}")  # it ran beside the killed one
    assert report.died == ()
    assert [r.status for r in records] == ["done", "done"]
    assert report.pool_restarts == 1  # the killed worker was replaced


def _pid() -> int:
    return os.getpid()


def _sleep(seconds: float) -> int:
    time.sleep(seconds)
    return os.getpid()


def _sleep_noting(seconds: float, note: Path) -> int:
    note.write_text(str(os.getpid()), encoding="utf-8")  # who runs this task
    time.sleep(seconds)
    return os.getpid()


def _pid_in(note: Path) -> int:
    deadline = time.monotonic() + 60
    while not (note.exists() and note.read_text(encoding="utf-8")):
        assert time.monotonic() < deadline, "task never started"
        time.sleep(0.05)
    return int(note.read_text(encoding="utf-8"))


def test_pool_blames_only_the_dead_workers_task(tmp_path: Path) -> None:
    pool = WorkerPool(2)
    try:
        slow = pool.submit(_sleep_noting, 2.0, tmp_path / "slow")
        victim = pool.submit(_sleep_noting, 60.0, tmp_path / "victim")
        slow_pid, victim_pid = _pid_in(tmp_path / "slow"), _pid_in(tmp_path / "victim")
        os.kill(victim_pid, signal.SIGKILL)
        with pytest.raises(WorkerDiedError, match="SIGKILL"):
            victim.result(timeout=60)
        assert slow.result(timeout=60) == slow_pid  # its neighbour finished normally
        assert pool.submit(_pid).result(timeout=60) != victim_pid  # replaced, still works
        assert pool.replaced == 1
    finally:
        pool.shutdown(cancel_futures=True)


def test_pool_kills_a_task_past_its_time_limit() -> None:
    pool = WorkerPool(1, task_timeout=0.5)
    try:
        # Built-ins only: a task naming a function of this module would make the new
        # worker import the test module first, which a loaded machine can stretch past
        # the 0.5 s limit.
        with pytest.raises(TaskTimeoutError, match=r"0\.5 s"):
            pool.submit(time.sleep, 30.0).result(timeout=60)
        assert pool.submit(os.getpid).result(timeout=60) > 0  # a new worker took over
        assert pool.replaced == 1
    finally:
        pool.shutdown()


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"workers": 100_000}, "more than"),
        ({"workers": -1}, r"0 \(this process\) or more"),
        ({"workers": 1, "run_timeout": 0.0}, "--run-timeout must be a positive"),
        ({"workers": 1, "run_timeout": float("inf")}, "--run-timeout must be a positive"),
    ],
)
def test_factory_options_are_checked(kwargs: dict[str, float], message: str) -> None:
    with pytest.raises(BatchError, match=message):
        make_factory(**kwargs)  # type: ignore[arg-type]


def test_the_workers_cap_allows_a_few_per_cpu() -> None:
    assert make_factory(workers=max_workers()).parallelism == max_workers()


def test_scheduler_timeout_must_be_positive() -> None:
    pytest.importorskip("distributed", reason="needs iapf[cluster]")
    with pytest.raises(BatchError, match="--scheduler-timeout must be a positive"):
        DaskFactory("tcp://127.0.0.1:9", timeout=-1.0)


@pytest.fixture(scope="module")
def empty_scheduler() -> Iterator[str]:
    distributed = pytest.importorskip("distributed", reason="needs iapf[cluster]")
    cluster = distributed.LocalCluster(
        n_workers=0,
        processes=False,
        protocol="tcp://",
        host="127.0.0.1",
        dashboard_address="127.0.0.1:0",
    )
    try:
        yield str(cluster.scheduler_address)
    finally:
        cluster.close()


def test_a_scheduler_without_workers_is_refused_in_time(empty_scheduler: str) -> None:
    started = time.monotonic()
    with pytest.raises(SchedulerError, match="has no workers"):
        DaskFactory(empty_scheduler, timeout=1.0)
    assert time.monotonic() - started < 20


@pytest.fixture(scope="module")
def two_workers() -> Iterator[str]:
    distributed = pytest.importorskip("distributed", reason="needs iapf[cluster]")
    cluster = distributed.LocalCluster(
        n_workers=2,
        threads_per_worker=1,
        processes=True,
        host="127.0.0.1",
        dashboard_address="127.0.0.1:0",
    )
    try:
        yield str(cluster.scheduler_address)
    finally:
        cluster.close()


@pytest.mark.slow
def test_on_dask_the_runner_stops_waiting_for_a_run_past_the_limit(
    tmp_path: Path, quick: list[RunSpec], two_workers: str
) -> None:
    warm = DaskFactory(two_workers)  # first tasks import the package on each worker
    try:
        with RunStore(tmp_path / "warm") as store:
            assert run_batch(quick, store, warm).done == len(quick)
    finally:
        warm.close()
    factory = DaskFactory(two_workers, run_timeout=4.0)
    try:
        _timed_batch(factory, [_long_run(), *quick[:1]], tmp_path / "timed")
    finally:
        factory.close()


def test_workers_that_cannot_start_fail_the_tasks_instead_of_respawning_forever() -> None:
    pool = WorkerPool(1, preload=("iapf_no_such_module",))
    try:
        with pytest.raises(PoolBrokenError, match="die before they start"):
            pool.submit(_pid).result(timeout=120)
        with pytest.raises(PoolBrokenError, match="die before they start"):
            pool.submit(_pid).result(timeout=1)  # at once: the pool knows
    finally:
        pool.shutdown()


def test_a_task_queued_behind_a_dying_one_runs_on_the_next_worker(tmp_path: Path) -> None:
    pool = WorkerPool(1)
    try:
        victim = pool.submit(_sleep_noting, 60.0, tmp_path / "victim")
        behind = pool.submit(_pid)  # sent to the same worker, waiting in its pipe
        victim_pid = _pid_in(tmp_path / "victim")
        os.kill(victim_pid, signal.SIGKILL)
        with pytest.raises(WorkerDiedError):
            victim.result(timeout=60)
        assert behind.result(timeout=60) != victim_pid  # not blamed: run again elsewhere
    finally:
        pool.shutdown()
