"""A process pool that knows which worker runs which task, and can kill one.

:class:`concurrent.futures.ProcessPoolExecutor` cannot say which task a dead worker
was running (every future in flight fails with ``BrokenProcessPool``, even when the
dead worker was idle), and cannot stop a running task. :class:`WorkerPool` gives
each worker its own pipe and at most :data:`DEPTH` tasks, run in the order sent (the
first unanswered one is the one running; the next waits in the pipe, so that the
worker never idles between tasks), so that:

- a worker that dies while running a task fails that task alone, with
  :class:`WorkerDiedError` (the task waiting behind it goes to another worker); a
  worker that dies idle fails nothing; either way it is replaced and the pool goes
  on;
- a task running longer than ``task_timeout`` seconds has its worker killed
  (SIGKILL) and replaced, and fails with :class:`TaskTimeoutError`;
- when workers cannot run tasks at all (they die before they are ready, a few in
  a row), every task fails with :class:`PoolBrokenError` instead of waiting.

Workers are spawn-started (no inherited state, safe beside threads and physics
clients), ignore SIGINT (Ctrl-C is the parent's to handle: it shuts the pool down)
and exit within half a second of the parent's death.
"""

from __future__ import annotations

import contextlib
import importlib
import multiprocessing
import os
import signal
import threading
import time
from collections import deque
from collections.abc import Callable
from concurrent.futures import Executor, Future
from dataclasses import dataclass, field
from multiprocessing.connection import Connection, wait
from typing import Any, TypeVar

from iapf.batch.quiet import import_quietly, quiet_imports

T = TypeVar("T")

#: How long a worker may take to exit after it is asked to [s], before it is killed.
_EXIT_GRACE = 5.0
#: A new worker's first message: imports done, ready for tasks.
_READY = "ready"
#: Workers in a row that may die before they are ready, before the pool gives up.
_START_FAILURES = 3
#: Tasks sent to a worker at once: the one it runs and the next.
DEPTH = 2


class WorkerDiedError(Exception):
    """The worker process running this task died (a signal, ``os._exit``, out of memory)."""


class TaskTimeoutError(Exception):
    """The task ran past the pool's time limit; its worker was killed."""


class PoolBrokenError(Exception):
    """The pool cannot run tasks at all (workers die before they start, say): no
    task is to blame."""


def _exit_with_parent(parent: int, period: float) -> None:
    while os.getppid() == parent:
        time.sleep(period)
    os._exit(1)  # the parent is gone (killed): nothing left to report to


def orphan_guard(parent: int, period: float = 0.5) -> None:
    """End this process within ``period`` [s] of the death of process ``parent``.

    Without it, workers of a batch killed with SIGKILL would wait for work forever.
    """
    threading.Thread(
        target=_exit_with_parent, args=(parent, period), name="orphan-guard", daemon=True
    ).start()


def _worker_main(conn: Connection, parent: int, preload: tuple[str, ...]) -> None:
    """A worker's loop: import ``preload``, say ready, then for each ``(fn, args)``
    received send back ``(ok, value or exception)``."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    orphan_guard(parent)
    for module in preload:  # before "ready": imports do not count against a task's time
        importlib.import_module(module)
    import_quietly(quiet_imports())
    conn.send(_READY)
    while True:
        try:
            message = conn.recv()
        except (EOFError, OSError):
            return
        if message is None:
            return
        fn, args = message
        try:
            reply: tuple[bool, Any] = (True, fn(*args))
        except Exception as exc:
            reply = (False, exc)
        try:
            conn.send(reply)
        except Exception as exc:  # an unpicklable result or exception: say so instead
            conn.send((False, RuntimeError(f"cannot send the result back: {exc!r}")))


@dataclass
class _Task:
    future: Future[Any]
    fn: Callable[..., Any]
    args: tuple[Any, ...]
    running: bool = False  # its future is set running (it went back to the queue)


@dataclass
class _Worker:
    process: Any  # multiprocessing's SpawnProcess (untyped)
    conn: Connection
    tasks: deque[_Task] = field(default_factory=deque)  # sent, unanswered; [0] runs
    started: float = 0.0  # when tasks[0] started
    ready: bool = False


class WorkerPool(Executor):
    """``workers`` spawn-started processes, one task each at a time.

    Parameters
    ----------
    workers
        Worker processes (at least 1).
    task_timeout
        Longest a task may run [s], counted from when its worker starts it; None
        for no limit.
    preload
        Modules each worker imports before taking tasks (so that their import time
        does not count against the first task's limit).
    """

    def __init__(
        self, workers: int, task_timeout: float | None = None, preload: tuple[str, ...] = ()
    ) -> None:
        if workers < 1:
            raise ValueError(f"workers must be at least 1, got {workers}")
        self._ctx = multiprocessing.get_context("spawn")
        self._timeout = task_timeout
        self._preload = preload
        self._queue: deque[_Task] = deque()
        self._lock = threading.Lock()
        self._wake_r, self._wake_w = self._ctx.Pipe(duplex=False)
        self._closing = False
        self._cancel = False
        self._broken: BaseException | None = None
        self._start_failures = 0
        self.replaced = 0
        self._workers = [self._spawn() for _ in range(workers)]
        self._thread = threading.Thread(target=self._manage, name="worker-pool", daemon=True)
        self._thread.start()

    def submit(self, fn: Callable[..., T], /, *args: Any, **kwargs: Any) -> Future[T]:
        """Queue ``fn(*args)`` (keyword arguments are not supported)."""
        if kwargs:
            raise TypeError("WorkerPool.submit takes positional arguments only")
        future: Future[T] = Future()
        with self._lock:
            if self._closing:
                raise RuntimeError("cannot submit to a pool that is shut down")
            if self._broken is not None:  # workers cannot start: every task fails alike
                future.set_exception(self._broken)
                return future
            self._queue.append(_Task(future, fn, args))
        self._wake()
        return future

    def shutdown(self, wait: bool = True, *, cancel_futures: bool = False) -> None:
        """Stop the pool: finish running and queued tasks first, unless ``cancel_futures``.

        With ``cancel_futures`` the queued tasks are cancelled and the running ones'
        workers killed (their futures cancelled too).
        """
        with self._lock:
            self._closing = True
            self._cancel = self._cancel or cancel_futures
        self._wake()
        if wait:
            self._thread.join()

    def _wake(self) -> None:
        with contextlib.suppress(OSError):
            self._wake_w.send_bytes(b"")

    def _spawn(self) -> _Worker:
        parent_conn, child_conn = self._ctx.Pipe()
        process = self._ctx.Process(
            target=_worker_main,
            args=(child_conn, os.getpid(), self._preload),
            name="iapf-worker",
            daemon=True,
        )
        process.start()
        child_conn.close()
        return _Worker(process, parent_conn)

    def _manage(self) -> None:
        try:
            while not self._finished():
                self._assign()
                self._poll()
        except PoolBrokenError as exc:
            self._fail_all(exc)
        except BaseException as exc:  # e.g. no process can be started: fail, never hang
            broken = PoolBrokenError(f"the pool stopped: {type(exc).__name__}: {exc}")
            self._fail_all(broken)
        finally:
            self._stop_workers()

    def _fail_all(self, exc: BaseException) -> None:
        """Fail every queued and running task with ``exc``; later ones fail at once."""
        with self._lock:
            self._broken = exc
            queued = list(self._queue)
            self._queue.clear()
        sent = [task for w in self._workers for task in w.tasks]
        for task in queued + sent:
            if task.running or task.future.set_running_or_notify_cancel():
                task.future.set_exception(exc)
        for worker in self._workers:
            worker.tasks.clear()

    def _finished(self) -> bool:
        with self._lock:
            if self._cancel:
                while self._queue:
                    task = self._queue.popleft()
                    if task.running:  # sent once, back from a dead worker: cannot cancel
                        task.future.set_exception(WorkerDiedError("the pool was shut down"))
                    else:
                        task.future.cancel()
                return True
            busy = any(w.tasks for w in self._workers)
            return self._closing and not self._queue and not busy

    def _assign(self) -> None:
        """Send queued tasks: first one to each idle worker, then one more behind each
        (only once every worker is up: a task is better off waiting for a starting
        worker than queued behind a busy one)."""
        everyone_up = all(w.ready for w in self._workers)
        for depth in range(DEPTH if everyone_up else 1):
            for worker in self._workers:
                if worker.ready and len(worker.tasks) == depth and not self._send_next(worker):
                    return

    def _send_next(self, worker: _Worker) -> bool:
        """Send the next queued task to ``worker``; False when the queue is empty."""
        while True:
            with self._lock:
                task = self._queue.popleft() if self._queue else None
            if task is None:
                return False
            if task.running or task.future.set_running_or_notify_cancel():
                break
        task.running = True
        try:
            worker.conn.send((task.fn, task.args))
        except OSError:  # the worker just died: the task waits for the next one
            with self._lock:
                self._queue.appendleft(task)
            return True
        except Exception as exc:  # unpicklable arguments
            task.future.set_exception(exc)
            return True
        if not worker.tasks:
            worker.started = time.monotonic()
        worker.tasks.append(task)
        return True

    def _poll(self) -> None:
        """Wait for a result, a death, a deadline or a wake-up, and handle it."""
        by_handle: dict[Any, _Worker] = {}
        for worker in self._workers:
            by_handle[worker.process.sentinel] = worker
            if worker.tasks or not worker.ready:
                by_handle[worker.conn] = worker
        ready = wait([self._wake_r, *by_handle], timeout=self._next_deadline())
        if self._wake_r in ready:
            while self._wake_r.poll():
                self._wake_r.recv_bytes()
        for handle in ready:
            owner = by_handle.get(handle)
            if owner is not None and owner in self._workers:
                self._settle(owner)
        self._enforce_deadlines()

    def _next_deadline(self) -> float | None:
        if self._timeout is None:
            return None
        starts = [w.started for w in self._workers if w.tasks]
        if not starts:
            return None
        return max(0.0, min(starts) + self._timeout - time.monotonic())

    def _settle(self, worker: _Worker) -> None:
        """A worker's pipe or sentinel is ready: take its reply, or handle its death."""
        if not worker.ready and worker.conn.poll():
            with contextlib.suppress(EOFError, OSError):  # else it died starting: see below
                worker.ready = worker.conn.recv() == _READY
                self._start_failures = 0
                return
        if worker.tasks and worker.conn.poll():
            try:
                ok, value = worker.conn.recv()
            except (EOFError, OSError):
                pass  # it died before or while replying
            else:
                task = worker.tasks.popleft()
                worker.started = time.monotonic()  # the next one starts now
                if ok:
                    task.future.set_result(value)
                else:
                    task.future.set_exception(value)
                return  # if it died after replying, its sentinel says so next time
        if worker.process.is_alive():
            return
        worker.process.join()
        self._retire(worker, WorkerDiedError(_death(worker.process.exitcode)))
        if not worker.ready:
            self._start_failures += 1
            if self._start_failures >= _START_FAILURES:
                death = _death(worker.process.exitcode)
                raise PoolBrokenError(f"worker processes die before they start ({death})")
        self._replace(worker)

    def _retire(self, worker: _Worker, error: BaseException) -> None:
        """Fail the task ``worker`` was running with ``error``; requeue the ones behind it."""
        if worker.tasks:
            worker.tasks.popleft().future.set_exception(error)
        with self._lock:
            self._queue.extendleft(reversed(worker.tasks))
        worker.tasks.clear()

    def _enforce_deadlines(self) -> None:
        if self._timeout is None:
            return
        now = time.monotonic()
        for worker in list(self._workers):
            if worker.tasks and now - worker.started >= self._timeout:
                worker.process.kill()
                worker.process.join(_EXIT_GRACE)
                message = f"still running after {self._timeout:g} s; its worker was killed"
                self._retire(worker, TaskTimeoutError(message))
                self._replace(worker)

    def _replace(self, worker: _Worker) -> None:
        worker.conn.close()
        index = self._workers.index(worker)
        self.replaced += 1
        with self._lock:
            stopping = (self._closing and not self._queue) or self._cancel
        if stopping:
            self._workers.pop(index)
            return
        self._workers[index] = self._spawn()

    def _stop_workers(self) -> None:
        with self._lock:
            cancel = self._cancel
        for worker in self._workers:
            if worker.tasks:  # only after cancel_futures: stop it, say why
                worker.process.kill()
                for task in worker.tasks:
                    task.future.set_exception(WorkerDiedError("the pool was shut down"))
                worker.tasks.clear()
            elif cancel:
                worker.process.kill()
            else:
                with contextlib.suppress(OSError):
                    worker.conn.send(None)
        for worker in self._workers:
            worker.process.join(_EXIT_GRACE)
            if worker.process.is_alive():
                worker.process.kill()
                worker.process.join()
            worker.conn.close()
        self._workers = []
        self._wake_r.close()
        self._wake_w.close()


def _death(exitcode: int | None) -> str:
    """How a worker process ended, from its exit code."""
    if exitcode is not None and exitcode < 0:
        try:
            name = signal.Signals(-exitcode).name
        except ValueError:
            name = f"signal {-exitcode}"
        return f"killed by {name}"
    return f"exited with status {exitcode}"
