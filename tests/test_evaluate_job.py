"""``evaluate`` on the batch engine: resumes an interrupted run, names files safely."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import pytest

from iapf.cli import main
from iapf.jobs.config import EvaluateConfig
from iapf.jobs.evaluate import evaluate
from iapf.sim.record import RunRecord
from iapf.world.assets import scenarios_dir

EN1 = scenarios_dir() / "en1.yaml"
EN3 = scenarios_dir() / "en3.yaml"


class Interrupt:
    """Progress callback that interrupts the evaluation after ``after`` runs."""

    def __init__(self, after: int | None = None) -> None:
        self.after = after
        self.seen: list[RunRecord] = []

    def __call__(self, record: RunRecord) -> None:
        self.seen.append(record)
        if self.after is not None and len(self.seen) >= self.after:
            raise KeyboardInterrupt


def _config(*files: Path, figures: bool = False) -> EvaluateConfig:
    return EvaluateConfig(
        scenarios=tuple(str(f) for f in files),
        planners=("tapf", "iapf"),
        plants=("kinematic",),
        figures=figures,
    )


def _rows(out: Path) -> list[dict[str, str]]:
    with (out / "runs.csv").open() as fh:
        return list(csv.DictReader(fh))


def test_an_interrupted_evaluation_resumes_without_redoing_finished_runs(tmp_path: Path) -> None:
    out, config = tmp_path / "out", _config(EN1, EN3)
    first = Interrupt(after=2)
    with pytest.raises(KeyboardInterrupt):
        evaluate(config, out, workers=0, on_record=first)
    assert not (out / "manifest.json").exists()  # nothing certified yet
    second = Interrupt()
    ev = evaluate(config, out, workers=0, on_record=second)
    done_first = {(r.scenario, r.planner) for r in first.seen}
    assert len(done_first) == 2
    assert ev.skipped == 2
    assert len(second.seen) == 2
    assert done_first.isdisjoint((r.scenario, r.planner) for r in second.seen)
    assert len(_rows(out)) == 4
    # A third call redoes nothing: even the timing comes back from the store.
    before = (out / "runs.csv").read_bytes()
    third = Interrupt()
    again = evaluate(config, out, workers=0, on_record=third)
    assert (third.seen, again.skipped) == ([], 4)
    assert (out / "runs.csv").read_bytes() == before


def test_cli_interrupt_is_one_line_and_exit_130(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    import iapf.jobs.evaluate as evaluate_job

    def interrupted(*args: object, **kwargs: object) -> None:
        raise KeyboardInterrupt

    monkeypatch.setattr(evaluate_job, "evaluate", interrupted)
    argv = ["evaluate", "--out", str(tmp_path / "o"), "--scenario", str(EN1), "--workers", "0"]
    assert main(argv) == 130
    err = capsys.readouterr().err
    assert "run the same command again to resume" in err
    assert "Traceback" not in err


def _scenario(folder: Path, name: str, goal_y: float) -> Path:
    text = EN1.read_text(encoding="utf-8").replace("name: EN1", f"name: {json.dumps(name)}")
    text = text.replace("goal: {x: 10.0, y: 5.0}", f"goal: {{x: 10.0, y: {goal_y}}}")
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"s{len(list(folder.iterdir()))}.yaml"
    path.write_text(text, encoding="utf-8")
    return path


@pytest.mark.slow
def test_file_names_are_safe_and_same_named_scenarios_stay_apart(tmp_path: Path) -> None:
    evil = _scenario(tmp_path / "in", "../../evil/x", 5.0)
    a = _scenario(tmp_path / "in", "twin", 5.0)
    b = _scenario(tmp_path / "in", "twin", 6.0)
    out = tmp_path / "deep" / "out"
    out.parent.mkdir()
    ev = evaluate(_config(evil, a, b, figures=True), out, workers=0)
    outside = [p for p in tmp_path.rglob("*.png") if out not in p.parents]
    assert outside == []
    figures = sorted(p.name for p in (out / "figures").iterdir())
    assert all("/" not in f and ".." not in f for f in figures)
    twins = [f for f in figures if f.startswith("field_twin-")]
    assert len(twins) == 4  # two scenarios x two planners, no file shared
    assert len(_rows(out)) == 6
    table = (out / "table2.md").read_text(encoding="utf-8")
    header = next(line for line in table.splitlines() if line.startswith("| criterion"))
    assert header.count("twin (") == 2  # one column each, labelled by content hash
    assert {str(f) for f in ev.files} >= {f"figures/{name}" for name in figures}


@pytest.mark.slow
def test_sigkill_midway_then_evaluate_again_redoes_no_finished_run(tmp_path: Path) -> None:
    import signal
    import sqlite3
    import subprocess
    import sys
    import time

    out = tmp_path / "out"
    files = [
        f
        for name in ("en1", "en2", "en3", "en4")
        for f in ("--scenario", str(scenarios_dir() / f"{name}.yaml"))
    ]
    argv = [sys.executable, "-m", "iapf", "evaluate", "--out", str(out), "--plants", "kinematic",
            "--workers", "0", "--no-figures", *files]  # fmt: skip
    proc = subprocess.Popen(argv, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)

    def stored() -> int:
        try:
            with sqlite3.connect(f"file:{out / 'runs.sqlite'}?mode=ro", uri=True) as con:
                return int(con.execute("SELECT COUNT(*) FROM runs").fetchone()[0])
        except sqlite3.Error:
            return 0

    deadline = time.monotonic() + 120.0
    while stored() < 2:
        assert proc.poll() is None, "evaluate ended before it could be killed"
        assert time.monotonic() < deadline, "evaluate made no progress"
        time.sleep(0.01)
    proc.kill()
    assert proc.wait(timeout=10) == -signal.SIGKILL
    before = stored()
    assert 2 <= before < 12, f"kill came too late: {before} runs stored"
    rerun = Interrupt()
    config = EvaluateConfig(
        scenarios=tuple(files[1::2]), planners=("tapf", "iapf", "iapf-literal"),
        plants=("kinematic",), figures=False,
    )  # fmt: skip
    ev = evaluate(config, out, workers=0, on_record=rerun)
    assert ev.skipped == before
    assert len(rerun.seen) == 12 - before
    assert len(_rows(out)) == 12


def test_a_failing_run_is_recorded_and_the_rest_is_reported(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    import iapf.batch.worker as worker

    real = worker.simulate

    def flaky(scenario: object, planner: str, plant: object) -> object:
        if planner == "tapf":
            raise RuntimeError("planner exploded")
        return real(scenario, planner, plant)  # type: ignore[arg-type]

    monkeypatch.setattr(worker, "simulate", flaky)
    out = tmp_path / "out"
    argv = ["evaluate", "--out", str(out), "--scenario", str(EN1), "--plants", "kinematic"]
    assert main([*argv, "--planners", "tapf,iapf", "--workers", "0", "--no-figures"]) == 1
    assert "2 runs (0 already stored), 1 reached the goal, 1 failed" in capsys.readouterr().out
    tapf, iapf = _rows(out)
    assert (tapf["reason"], tapf["d_trav_m"]) == ("", "")
    assert tapf["message"] == "RuntimeError: planner exploded"
    assert iapf["reason"] == "reached"
    table = (out / "table2.md").read_text(encoding="utf-8")
    assert "## iapf" in table
    assert "## tapf" not in table  # a failed run has no cells to compare
