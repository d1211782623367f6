"""Edges of the command line, through the real ``python -m iapf``: one line and exit 2
for a bad option, 130 and no traceback on Ctrl-C, ``run --check`` for scripts."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
BATCH = ["batch", "--random", "1", "--plants", "kinematic", "--no-figures"]

#: (arguments after ``batch ... --out DIR``, a fragment of the one-line message)
BAD_BATCH_OPTIONS = {
    "workers_above_cap": (["--workers", "1000"], "--workers 1000 is more than"),
    "workers_negative": (["--workers", "-3"], "--workers must be 0"),
    "min_gap_negative": (["--min-gap", "-1"], "bad random-scene option --min-gap"),
    "radius_reversed": (["--radius", "0.7-0.3"], "bad random-scene option --radius"),
    "moving_fraction_above_one": (["--moving-fraction", "2"], "--moving-fraction"),
    "time_limit_huge": (["--time-limit", "1e300"], "--time-limit"),
    "time_limit_too_many_steps": (["--time-limit", "10000"], "--time-limit: time_limit 10000 s"),
    "scheduler_timeout_negative": (
        ["--scheduler", "tcp://127.0.0.1:9", "--scheduler-timeout", "-1"],
        "--scheduler-timeout must be a positive number of seconds",
    ),
    "scheduler_bad_scheme": (["--scheduler", "nonsense://x"], "not a Dask scheduler address"),
    "scheduler_bad_port": (["--scheduler", "tcp://127.0.0.1:port"], "not a Dask scheduler"),
    "scheduler_port_range": (["--scheduler", "tcp://127.0.0.1:99999"], "port in 1-65535"),
    "scheduler_tls": (["--scheduler", "tls://127.0.0.1:9"], "tls:// is not supported"),
    "scheduler_inproc": (["--scheduler", "inproc://x"], "inproc:// is not supported"),
    "sweep_underscore": (["--sweep", "xi=1_0"], "'1_0' is not a number"),
    "run_timeout_zero": (["--run-timeout", "0"], "--run-timeout must be a positive"),
}


def _iapf(args: list[str], timeout: float = 120) -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "MPLBACKEND": "Agg"}
    return subprocess.run(
        [sys.executable, "-m", "iapf", *args],
        capture_output=True,
        text=True,
        timeout=timeout,
        check=False,
        env=env,
    )


@pytest.fixture(scope="module")
def bad_batch_results(
    tmp_path_factory: pytest.TempPathFactory,
) -> dict[str, subprocess.CompletedProcess[str]]:
    root = tmp_path_factory.mktemp("edges")
    with ThreadPoolExecutor(2) as pool:
        futures = {
            name: pool.submit(_iapf, [*BATCH, "--out", str(root / name), *extra])
            for name, (extra, _) in BAD_BATCH_OPTIONS.items()
        }
        return {name: f.result() for name, f in futures.items()}


@pytest.mark.parametrize("name", sorted(BAD_BATCH_OPTIONS))
def test_a_bad_batch_option_is_one_line_and_exit_2(
    bad_batch_results: dict[str, subprocess.CompletedProcess[str]], name: str
) -> None:
    done = bad_batch_results[name]
    lines = [ln for ln in done.stderr.splitlines() if ln.strip()]
    assert done.returncode == 2, done.stderr
    assert len(lines) == 1, done.stderr  # no traceback, no pydantic dump, no __del__ noise
    assert BAD_BATCH_OPTIONS[name][1] in lines[0]
    assert "http" not in lines[0]


def test_run_check_exits_1_unless_the_goal_is_reached(tmp_path: Path) -> None:
    # on the ideal plant, EN2 (GNRON) leaves TAPF stuck short of the goal; IAPF reaches it
    stuck = ["run", "EN2", "--planner", "tapf", "--out", str(tmp_path / "a")]
    reached = ["run", "EN2", "--planner", "iapf", "--out", str(tmp_path / "b")]
    with ThreadPoolExecutor(2) as pool:
        checked = list(pool.map(_iapf, [[*stuck, "--check"], [*reached, "--check"], stuck]))
    assert "stuck" in checked[0].stdout
    assert [c.returncode for c in checked] == [1, 0, 0]


@pytest.mark.slow
def test_ctrl_c_in_evaluate_exits_130_without_a_traceback(tmp_path: Path) -> None:
    out = tmp_path / "ev"
    command = [sys.executable, "-m", "iapf", "evaluate", "--out", str(out), "--no-figures"]
    env = {**os.environ, "MPLBACKEND": "Agg"}
    child = subprocess.Popen(
        command,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=env,
        start_new_session=True,
        # As a shell starts a command: SIGINT at its default, whatever this process
        # inherited (an ignored SIGINT survives exec, and Ctrl-C would then do nothing).
        preexec_fn=_default_sigint,
    )
    deadline = time.monotonic() + 300.0  # imports done and a run finished, however loaded
    while time.monotonic() < deadline and not (
        (out / "runs.sqlite").exists() and _finished_runs_kept(out) >= 1
    ):
        assert child.poll() is None, child.communicate()[1]
        time.sleep(0.2)
    os.killpg(child.pid, signal.SIGINT)  # what Ctrl-C in a terminal sends: the whole group
    _, stderr = child.communicate(timeout=120)
    assert child.returncode == 130, stderr
    assert "Traceback" not in stderr
    assert "interrupted" in stderr.strip().splitlines()[-1]
    assert _finished_runs_kept(out) >= 1


def _default_sigint() -> None:
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _finished_runs_kept(out: Path) -> int:
    """Runs that finished before the interrupt and are kept in ``out``."""
    partial = out / "runs.interrupted.csv"
    if partial.exists():
        return len(partial.read_text(encoding="utf-8").splitlines()) - 1  # less the header
    from iapf.batch.store import RunStore  # an evaluation kept in a run store

    with RunStore(out, lock=False) as store:
        return store.count()
