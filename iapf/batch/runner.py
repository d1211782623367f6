"""Run a batch of :class:`RunSpec` on an executor into a :class:`RunStore`, resumably.

Runs already in the store are skipped (``done`` ones always, ``failed`` ones unless
``retry_failed``). The rest are submitted through a bounded window (the factory's
``window``: twice the workers of a process pool, four times a Dask cluster's
threads), and each outcome is recorded as it arrives, so a batch killed at any point
loses at most the runs in flight. A process pool gets one run per task; a Dask
cluster gets a few (the factory's ``chunk``), since each task's trip through the
scheduler costs milliseconds.

The local pool (:class:`~iapf.batch.pool.WorkerPool`) knows which worker runs which
run: a worker that dies (segfault, abort, out of memory, a stray ``kill``) fails
the run it was running, and only that one (an idle worker's death fails nothing),
and is replaced. A run that passes the run time limit (``run_timeout``) is recorded
as ``failed`` with that reason, and the batch goes on: the local pool kills and
replaces its worker, the serial executor interrupts it, and on a Dask cluster the
runner stops waiting for it, counting its time from when it could have started
(when fewer tasks than the cluster has threads were ahead of it).

An executor that can only say that its pool broke (``BrokenProcessPool``, where the
dead run cannot be told from its innocent neighbours) is rebuilt, and the runs that
were in flight are rerun one at a time; a suspect that breaks the pool alone is
recorded as ``failed`` with the death as its error, and the others complete
normally. Other executor errors (a Dask ``KilledWorker``, say) are recorded as the
run's failure.
"""

from __future__ import annotations

import logging
import time
from collections import deque
from collections.abc import Callable, Sequence
from concurrent.futures import (
    FIRST_COMPLETED,
    Executor,
    Future,
    ProcessPoolExecutor,
    wait,
)
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass, field

from iapf.batch.errors import BatchError
from iapf.batch.executors import ExecutorFactory
from iapf.batch.pool import PoolBrokenError, TaskTimeoutError, WorkerDiedError, WorkerPool
from iapf.batch.spec import RunSpec, unique_specs
from iapf.batch.store import RunStore
from iapf.batch.worker import RunOutcome, describe_exception, execute_chunk, failed_outcome
from iapf.sim.record import RunRecord

_LOG = logging.getLogger(__name__)

#: Error text of a run whose worker process died.
DIED: str = "worker process died while running this run"
#: Error text of a run stopped at the run time limit.
TIMED_OUT: str = "run took longer than the run time limit"


@dataclass(frozen=True)
class BatchReport:
    """What one call of :func:`run_batch` did.

    Attributes
    ----------
    total
        Distinct runs asked for.
    skipped
        Already in the store, not run again.
    done, failed
        Runs recorded by this call, by status.
    died
        Hashes of the runs whose worker process died (also counted in ``failed``).
    timed_out
        Hashes of the runs stopped at the run time limit (also counted in ``failed``).
    pool_restarts
        How many times a worker process was replaced (after a death or a time-out)
        or the whole executor rebuilt (after a broken pool).
    wall_time_s
        Wall time of the call [s].
    """

    total: int
    skipped: int
    done: int
    failed: int
    died: tuple[str, ...] = field(default=())
    timed_out: tuple[str, ...] = field(default=())
    pool_restarts: int = 0
    wall_time_s: float = 0.0


OnRecord = Callable[[RunSpec, RunRecord], None]


def _shutdown(executor: Executor) -> None:
    """Shut ``executor`` down, dropping queued work where it supports that."""
    if isinstance(executor, ProcessPoolExecutor | WorkerPool):
        executor.shutdown(wait=True, cancel_futures=True)
    else:  # Dask's ClientExecutor has no cancel_futures
        executor.shutdown(wait=True)


class _Loop:
    """Submission window, recording, and recovery from a broken pool.

    A task is a chunk of runs (:func:`execute_chunk`); a process pool uses chunks of
    one, so a dead worker is always pinned to one run.
    """

    def __init__(
        self, factory: ExecutorFactory, store: RunStore, on_record: OnRecord | None, chunk: int
    ) -> None:
        self.factory = factory
        self.store = store
        self.on_record = on_record
        self.chunk = chunk
        self.executor: Executor = factory.new()
        self.in_flight: dict[Future[list[RunOutcome]], tuple[RunSpec, ...]] = {}
        # when each task could have started, for a time limit the executor does not enforce
        self.started: dict[Future[list[RunOutcome]], float] = {}
        self.suspects: deque[RunSpec] = deque()
        self.done = self.failed = self.restarts = 0
        self.died: list[str] = []
        self.timed_out: list[str] = []

    def record(self, spec: RunSpec, outcome: RunOutcome) -> None:
        record = self.store.record(spec, outcome)
        if record.done:
            self.done += 1
        else:
            self.failed += 1
        if self.on_record is not None:
            self.on_record(spec, record)

    def submit(self, specs: tuple[RunSpec, ...]) -> bool:
        try:
            self.in_flight[self.executor.submit(execute_chunk, specs)] = specs
        except BrokenProcessPool:
            return False
        return True

    def runs_in_flight(self) -> int:
        return sum(len(c) for c in self.in_flight.values())

    def collect(self, futures: set[Future[list[RunOutcome]]]) -> list[RunSpec]:
        """Record finished tasks; return the runs lost to a broken pool."""
        lost: list[RunSpec] = []
        for future in futures:
            specs = self.in_flight.pop(future)
            self.started.pop(future, None)
            try:
                outcomes = future.result()
            except BrokenProcessPool:
                lost += specs
                continue
            except PoolBrokenError as exc:  # nothing can run: no run is to blame
                raise BatchError(f"the local worker pool cannot run: {exc}") from None
            except WorkerDiedError as exc:  # a pool that knows whose worker died
                self.died += [spec.run_hash for spec in specs]
                outcomes = [failed_outcome(spec, f"{DIED} ({exc})") for spec in specs]
            except TaskTimeoutError as exc:
                outcomes = [self.timeout_outcome(spec, str(exc)) for spec in specs]
            except Exception as exc:  # executor-level: KilledWorker, cancelled, pickling, ...
                error = describe_exception(exc)
                outcomes = [failed_outcome(spec, error) for spec in specs]
            for spec, outcome in zip(specs, outcomes, strict=True):
                self.record(spec, outcome)
        return lost

    def timeout_outcome(self, spec: RunSpec, detail: str) -> RunOutcome:
        """A ``failed`` outcome for a run stopped at the time limit."""
        self.timed_out.append(spec.run_hash)
        limit = self.factory.run_timeout
        return failed_outcome(spec, f"{TIMED_OUT} ({limit:g} s, --run-timeout): {detail}")

    def expire(self) -> None:
        """Give up on tasks past the time limit (executors that do not enforce it)."""
        limit = self.factory.run_timeout
        if limit is None or self.factory.enforces_timeout:
            return
        now = time.monotonic()
        for k, future in enumerate(list(self.in_flight)):  # in submission order
            if k < self.factory.parallelism:
                self.started.setdefault(future, now)
        for future, start in list(self.started.items()):
            specs = self.in_flight[future]
            if future.done() or now - start < limit * len(specs):
                continue
            future.cancel()
            del self.in_flight[future], self.started[future]
            detail = f"no result after {now - start:.0f} s; the runner stopped waiting for it"
            for spec in specs:
                self.record(spec, self.timeout_outcome(spec, detail))

    def next_deadline(self) -> float | None:
        """Seconds until the first task passes the time limit (None: none is timed here)."""
        limit = self.factory.run_timeout
        if limit is None or self.factory.enforces_timeout or not self.started:
            return None
        now = time.monotonic()
        ends = [t + limit * len(self.in_flight[f]) - now for f, t in self.started.items()]
        return max(0.0, min(ends))

    def broken(self, lost: list[RunSpec]) -> None:
        """The pool broke: settle what is in flight, rebuild it, then blame or suspect."""
        if self.in_flight:
            wait(self.in_flight)
            lost += self.collect(set(self.in_flight))
        _shutdown(self.executor)
        self.count_replaced(self.executor)
        self.executor = self.factory.new()
        self.restarts += 1
        if len(lost) == 1:  # the only run in flight: it killed its worker
            self.died.append(lost[0].run_hash)
            self.record(lost[0], failed_outcome(lost[0], f"{DIED} (BrokenProcessPool)"))
        else:
            self.suspects.extend(lost)
        _LOG.warning("a worker process died; pool rebuilt, %d run(s) to rerun alone", len(lost))

    def run(self, todo: deque[RunSpec]) -> None:
        window = max(1, self.factory.window)
        while todo or self.suspects or self.in_flight:
            if self.suspects:  # isolate: one suspect at a time, nothing beside it
                if not self.in_flight:
                    spec = self.suspects.popleft()
                    if not self.submit((spec,)):
                        self.suspects.appendleft(spec)
                        self.broken([])
                        continue
            else:
                while todo and self.runs_in_flight() < window:
                    chunk = tuple(todo.popleft() for _ in range(min(self.chunk, len(todo))))
                    if not self.submit(chunk):
                        todo.extendleft(reversed(chunk))
                        self.broken([])
                        break
            if not self.in_flight:
                continue
            self.expire()
            finished, _ = wait(
                self.in_flight, timeout=self.next_deadline(), return_when=FIRST_COMPLETED
            )
            lost = self.collect(finished)
            if lost:
                self.broken(lost)
            self.expire()

    def close(self) -> None:
        _shutdown(self.executor)
        self.count_replaced(self.executor)

    def count_replaced(self, executor: Executor) -> None:
        """Add the workers a :class:`WorkerPool` replaced to the restarts."""
        if isinstance(executor, WorkerPool):
            self.restarts += executor.replaced


def chunk_size(factory: ExecutorFactory, runs: int) -> int:
    """Runs per task: the factory's ``chunk``, smaller when the batch is too short to
    give every worker a few tasks."""
    return max(1, min(factory.chunk, runs // (2 * max(1, factory.parallelism))))


def run_batch(
    specs: Sequence[RunSpec],
    store: RunStore,
    factory: ExecutorFactory,
    *,
    retry_failed: bool = False,
    on_record: OnRecord | None = None,
    on_start: Callable[[int, int], None] | None = None,
) -> BatchReport:
    """Run every spec not yet in ``store`` and record each outcome as it arrives.

    Parameters
    ----------
    specs
        The batch; repeated hashes are run once.
    store
        Where outcomes go (and what is skipped).
    factory
        Makes the executor (see :mod:`iapf.batch.executors`).
    retry_failed
        Run again the runs recorded as ``failed``.
    on_record
        Called in this process with each run's record as it is stored (progress bars).
    on_start
        Called once with (runs to do, runs skipped) before the first submission.

    Returns
    -------
    BatchReport
    """
    started = time.perf_counter()
    batch = unique_specs(list(specs))
    status = store.statuses()
    skip = {"done", "failed"} if not retry_failed else {"done"}
    todo = deque(s for s in batch if status.get(s.run_hash) not in skip)
    skipped = len(batch) - len(todo)
    _LOG.info("batch: %d runs, %d already stored, on %s", len(batch), skipped, factory.kind)
    if on_start is not None:
        on_start(len(todo), skipped)
    loop = _Loop(factory, store, on_record, chunk_size(factory, len(todo)))
    try:
        loop.run(todo)
    finally:
        loop.close()
    return BatchReport(
        total=len(batch),
        skipped=skipped,
        done=loop.done,
        failed=loop.failed,
        died=tuple(loop.died),
        timed_out=tuple(loop.timed_out),
        pool_restarts=loop.restarts,
        wall_time_s=time.perf_counter() - started,
    )
