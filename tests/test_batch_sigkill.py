"""SIGKILL midway, restart: every run present exactly once (really kills the process)."""

from __future__ import annotations

import os
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import pytest

from iapf.batch import BatchPlan, RunStore, SceneConfig, build_specs

SCENES, SEED, LIMIT = 40, 2, 8.0
ARGS = [
    "batch", "--random", str(SCENES), "--seed", str(SEED), "--time-limit", str(LIMIT),
    "--planners", "tapf,iapf", "--plants", "kinematic", "--workers", "2", "--no-figures",
]  # fmt: skip


def _children(pid: int) -> list[int]:
    """Pids whose parent is ``pid`` (Linux /proc)."""
    found = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                stat = (entry / "stat").read_text()
            except OSError:
                continue
            if int(stat.rsplit(")", 1)[1].split()[1]) == pid:
                found.append(int(entry.name))
    return found


def _count(db: Path) -> int:
    if not db.exists():
        return 0
    try:
        with sqlite3.connect(f"file:{db}?mode=ro", uri=True, timeout=1.0) as con:
            return int(con.execute("SELECT COUNT(*) FROM runs").fetchone()[0])
    except sqlite3.OperationalError:  # schema not created yet
        return 0


def _batch(out: Path) -> subprocess.Popen[bytes]:
    return subprocess.Popen(
        [sys.executable, "-m", "iapf", *ARGS, "--out", str(out)],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
    )


def _reap(pids: list[int]) -> list[int]:
    """Wait for the dead batch's pool workers to exit; kill and return any that linger."""
    deadline = time.monotonic() + 10.0
    lingering = []
    for pid in pids:
        while Path(f"/proc/{pid}").exists() and time.monotonic() < deadline:
            time.sleep(0.05)
        if Path(f"/proc/{pid}").exists():
            lingering.append(pid)
            os.kill(pid, signal.SIGKILL)
    return lingering


@pytest.mark.slow
@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
def test_sigkill_midway_then_restart_gives_every_run_exactly_once(tmp_path: Path) -> None:
    out = tmp_path / "out"
    expected = {
        s.run_hash
        for s in build_specs(
            BatchPlan(
                random=SCENES,
                seed=SEED,
                scene=SceneConfig(time_limit=LIMIT),
                planners=("tapf", "iapf"),
                plants=("kinematic",),
            )
        )
    }
    assert len(expected) == 2 * SCENES
    proc = _batch(out)
    db = out / "runs.sqlite"
    deadline = time.monotonic() + 120.0
    while _count(db) < 10:
        assert proc.poll() is None, "batch ended before it could be killed"
        assert time.monotonic() < deadline, "batch made no progress"
        time.sleep(0.01)
    workers = _children(proc.pid)
    os.kill(proc.pid, signal.SIGKILL)
    assert proc.wait(timeout=10) == -signal.SIGKILL
    assert workers, "the batch had no worker processes"
    assert _reap(workers) == [], "pool workers outlived the killed batch"
    assert proc.stderr is not None
    proc.stderr.close()
    stored = _count(db)
    assert 10 <= stored < len(expected), f"kill came too late: {stored} runs stored"

    again = _batch(out)
    _, err = again.communicate(timeout=300)
    assert again.returncode == 0, err.decode()

    with RunStore(out) as store:
        records = store.records()
        hashes = [r.run_hash for r in records]
        assert len(hashes) == len(set(hashes)) == len(expected)
        assert set(hashes) == expected
        assert {r.status for r in records} == {"done"}
        files = {p.name for p in (out / "trajectories").glob("*/*.npz")}
        assert files == {f"{h}.npz" for h in hashes}
        assert not list((out / "trajectories").glob("*/*.tmp"))
        for h in hashes[:: len(hashes) // 10]:
            assert store.load_trajectory(h)["t"].size > 1
    csv_rows = (out / "runs.csv").read_text().splitlines()
    assert len(csv_rows) == len(expected) + 1
