"""What the progress bar says: a resumed job's wording and a steady ETA.

The wording is read off a real terminal: the command runs with its stderr on a
pseudo-terminal, as a user's shell gives it. The ETA is checked on the bar itself with
a clock the test moves, so the runs' lengths are exact.
"""

from __future__ import annotations

import fcntl
import io
import os
import re
import sqlite3
import struct
import subprocess
import sys
import termios
from pathlib import Path

import pytest

from iapf.cli._progress import RunBar

BATCH = ["batch", "--random", "3", "--plants", "kinematic", "--planners", "iapf"]
BATCH += ["--workers", "0"]


def _on_a_terminal(args: list[str]) -> tuple[int, str]:
    """Run ``python -m iapf ARGS`` with stderr on a pseudo-terminal; status and stderr."""
    master, slave = os.openpty()
    # a terminal 160 columns wide (a new pseudo-terminal has none, and the bar fits its width)
    fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 40, 160, 0, 0))
    try:
        done = subprocess.Popen(
            [sys.executable, "-m", "iapf", *args],
            stdout=subprocess.DEVNULL,
            stderr=slave,
            env={**os.environ, "MPLBACKEND": "Agg"},
        )
        os.close(slave)
        chunks = []
        while True:
            try:
                chunk = os.read(master, 4096)
            except OSError:  # the other end closed
                break
            if not chunk:
                break
            chunks.append(chunk)
        status = done.wait(timeout=300)
    finally:
        os.close(master)
    return status, b"".join(chunks).decode("utf-8", "replace")


@pytest.mark.slow
def test_a_resumed_batch_says_how_many_runs_it_kept(tmp_path: Path) -> None:
    out = tmp_path / "b"
    status, first = _on_a_terminal([*BATCH, "--out", str(out)])
    assert status == 0, first
    assert "done before" not in first  # nothing was there before
    assert "3/3" in first
    with sqlite3.connect(out / "runs.sqlite") as db:  # one run lost, as after a crash
        db.execute("DELETE FROM runs WHERE run_hash = (SELECT MIN(run_hash) FROM runs)")
    status, again = _on_a_terminal([*BATCH, "--out", str(out)])
    assert status == 0, again
    assert "(2 done before, kept)" in again
    assert "1/1" in again  # the bar counts what is left to do, not what was kept
    assert "stored)" not in again  # the old wording that read as "nothing saved"


class _Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


class _Clock:
    def __init__(self) -> None:
        self.now = 1000.0

    def __call__(self) -> float:
        return self.now


_ETA = re.compile(r"<(\d+):(\d+)")


def _etas(
    monkeypatch: pytest.MonkeyPatch, lengths: list[float], smoothing: float | None
) -> list[int]:
    """The ETA [s] the bar shows after each run of ``lengths`` [s] (from the second on)."""
    import tqdm.std

    clock = _Clock()
    monkeypatch.setattr(tqdm.std, "time", clock)  # what each bar reads its time from
    screen = _Terminal()
    monkeypatch.setattr("sys.stderr", screen)
    if smoothing is not None:  # the same bar with another smoothing, for the contrast
        made = tqdm.std.tqdm
        monkeypatch.setattr(
            "iapf.cli._progress.tqdm", lambda *a, **k: made(*a, **{**k, "smoothing": smoothing})
        )
    bar = RunBar(len(lengths), "batch")
    assert bar._bar is not None
    bar._bar.mininterval = 0.0
    bar._bar.miniters = 1
    shown = []
    for length in lengths:
        clock.now += length
        bar.advance()
        found = _ETA.findall(screen.getvalue().rsplit("\r", 1)[-1])
        if found:
            minutes, seconds = found[-1]
            shown.append(60 * int(minutes) + int(seconds))
    bar.close()
    return shown[1 : len(lengths) // 2]  # while there is something left to estimate


#: Runs differing in length by 10x, in an order that fools a moving average [s].
LENGTHS = [10.0, 1.0, 1.0, 10.0, 1.0, 1.0] * 6


def _ratios(shown: list[int]) -> list[float]:
    """Each ETA shown over the time truly left then, from the second cycle of runs on."""
    left = [sum(LENGTHS[k:]) for k in range(2, 2 + len(shown))]
    return [eta / true for eta, true in zip(shown, left, strict=True)][6:]


def test_the_eta_holds_steady_when_runs_differ_in_length(monkeypatch: pytest.MonkeyPatch) -> None:
    ratios = _ratios(_etas(monkeypatch, LENGTHS, smoothing=None))
    assert len(ratios) >= 8
    # once every kind of run has been seen, the estimate stays near the truth: never
    # under 0.9 of it (a user is not told "almost done" too early), never over 1.3
    assert min(ratios) >= 0.9, ratios
    assert max(ratios) <= 1.3, ratios


def test_a_moving_average_eta_would_fail_the_same_check(monkeypatch: pytest.MonkeyPatch) -> None:
    # tqdm's default smoothing (0.3) on the same runs: the check above says no
    ratios = _ratios(_etas(monkeypatch, LENGTHS, smoothing=0.3))
    assert min(ratios) < 0.9 or max(ratios) > 1.3, ratios
