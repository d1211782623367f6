"""A progress bar on the terminal for long commands: runs done, failed, and an ETA.

Drawn by tqdm on stderr, only when stderr is a terminal and ``--quiet`` is not
given, so logs and pipes stay clean.
"""

from __future__ import annotations

import sys
from types import TracebackType
from typing import Any

from tqdm import tqdm


class RunBar:
    """Counts finished runs; failed ones are shown apart.

    Parameters
    ----------
    total
        Runs to do (None when not known yet; see :meth:`start`).
    desc
        Label in front of the bar.
    quiet
        Draw nothing.
    """

    def __init__(
        self, total: int | None = None, desc: str = "runs", *, quiet: bool = False
    ) -> None:
        self.quiet = quiet or not sys.stderr.isatty()
        self.desc = desc
        self.failed = 0
        self._bar: tqdm[Any] | None = None
        if total is not None:
            self.start(total)

    def start(self, total: int, desc: str | None = None) -> None:
        """Begin (or restart) the bar at 0 of ``total``."""
        self.close()
        self._bar = tqdm(
            total=total,
            unit="run",
            file=sys.stderr,
            disable=self.quiet,
            desc=desc or self.desc,
            dynamic_ncols=True,
            # the ETA from the mean rate since the start: runs differ in length by 10x,
            # so tqdm's default moving average swings with the last few
            smoothing=0.0,
        )
        self._bar.set_postfix(failed=self.failed, refresh=False)

    def advance(self, *, failed: bool = False) -> None:
        """One more run finished (``failed``: it ended in an error or a fault)."""
        if self._bar is None:
            return
        if failed:
            self.failed += 1
            self._bar.set_postfix(failed=self.failed, refresh=False)
        self._bar.update(1)

    def close(self) -> None:
        """Remove the bar from the terminal."""
        if self._bar is not None:
            self._bar.close()
            self._bar = None

    def __enter__(self) -> RunBar:
        return self

    def __exit__(
        self,
        kind: type[BaseException] | None,
        value: BaseException | None,
        trace: TracebackType | None,
    ) -> None:
        self.close()


def resumed_desc(name: str, skipped: int) -> str:
    """The bar's label: ``name``, and how many runs an earlier call already finished."""
    return f"{name} ({skipped} done before, kept)" if skipped else name


class JobBar:
    """A job's :class:`iapf.jobs.protocol.Progress` on the terminal: a :class:`RunBar`
    named after the job, drawn once the job knows how many runs it has to do."""

    def __init__(self, name: str, *, quiet: bool = False) -> None:
        self.name = name
        self.bar = RunBar(desc=name, quiet=quiet)

    def start(self, todo: int, skipped: int) -> None:
        """Begin at 0 of ``todo`` runs; ``skipped`` an earlier call finished."""
        self.bar.start(todo, desc=resumed_desc(self.name, skipped))

    def advance(self, *, failed: bool = False) -> None:
        """One more run finished."""
        self.bar.advance(failed=failed)

    def __enter__(self) -> JobBar:
        return self

    def __exit__(
        self,
        kind: type[BaseException] | None,
        value: BaseException | None,
        trace: TracebackType | None,
    ) -> None:
        self.bar.close()
