"""``iapf barn``: world selection, the challenge's summary, the job, its refusals."""

from __future__ import annotations

import csv
import math
import shutil
from pathlib import Path

import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.stats import binomtest

from iapf.analysis.agreement import Judged, judge
from iapf.analysis.barn_score import barn_score
from iapf.batch import SerialFactory
from iapf.batch.barn import (
    BarnRun,
    judge_records,
    load_barn_worlds,
    parse_worlds,
    select_worlds,
    summarize_barn,
    worst_worlds,
)
from iapf.batch.errors import BatchError
from iapf.cli import main
from iapf.jobs.barn import barn
from iapf.jobs.config import BarnConfig, JobConfigError, make_config
from iapf.jobs.reproduce import default_out
from iapf.sim.metrics import Metrics
from iapf.sim.record import RunRecord
from iapf.world.barn import barn_scenario
from iapf.world.scenario import load_scenario

DATA = Path(__file__).parents[1] / "sim_assets" / "barn"


def test_world_ranges_and_lists() -> None:
    assert parse_worlds("0-3,7, 2") == (0, 1, 2, 3, 7)
    assert parse_worlds("299") == (299,)


@pytest.mark.parametrize("text", ["3-1", "a", "", "1,,2", "-4", "0-1000000"])
def test_bad_world_selection_is_refused(text: str) -> None:
    with pytest.raises(BatchError, match="--worlds"):
        parse_worlds(text)


def test_selection_keeps_the_folder_s_worlds() -> None:
    assert select_worlds([0, 2, 250], "0-10") == [0, 2]
    with pytest.raises(BatchError, match="none of these worlds"):
        select_worlds([0, 2, 250], "1,3")
    with pytest.raises(BatchError, match="only 3 worlds"):
        select_worlds([0, 2, 250], "", sample=4)


@given(st.integers(1, 150), st.integers(0, 2**32 - 1))
def test_sample_is_a_seeded_subset_of_the_right_size(n: int, seed: int) -> None:
    pool = list(range(0, 300, 2))
    chosen = select_worlds(pool, "", n, seed)
    assert len(set(chosen)) == n == len(chosen)
    assert set(chosen) <= set(pool)
    assert chosen == sorted(chosen) == select_worlds(pool, "", n, seed)


def test_sample_is_uniform() -> None:
    # 2000 draws of 50 of 150 worlds: each world is drawn 2000 / 3 times on average.
    pool = list(range(0, 300, 2))
    counts = dict.fromkeys(pool, 0)
    for seed in range(2000):
        for k in select_worlds(pool, "", 50, seed):
            counts[k] += 1
    expected = 2000 * 50 / 150
    # binomial sd = sqrt(2000 * 1/3 * 2/3) = 21; 5 sd either side
    assert all(abs(c - expected) < 5 * 21.1 for c in counts.values())


def _run(world: int, outcome: str, score: float, plant: str = "kinematic") -> BarnRun:
    return BarnRun(
        world=world,
        planner="dwa",
        plant=plant,
        outcome=outcome,
        reason={"success": "reached", "collision": "collision"}.get(outcome, "timeout"),
        success=outcome == "success",
        time_s=20.0,
        score=score,
        optimal_length_m=13.59,
        clearance_mean_m=0.5 + world / 1000,
        frechet_to_ideal_m=math.nan,
        agrees=None,
        agreement="",
        run_hash=f"h{world}",
    )


def test_summary_rates_and_wilson_intervals_against_scipy() -> None:
    runs = [_run(k, "success", 0.3) for k in range(44)]
    runs += [_run(100 + k, "collision", 0.0) for k in range(2)]
    runs += [_run(200 + k, "timeout", 0.0) for k in range(4)]
    (s,) = summarize_barn(runs)
    assert (s.runs, s.success_rate, s.collision_rate, s.timeout_rate) == (50, 0.88, 0.04, 0.08)
    for k, low, high in [
        (44, s.success_ci95_low, s.success_ci95_high),
        (2, s.collision_ci95_low, s.collision_ci95_high),
        (4, s.timeout_ci95_low, s.timeout_ci95_high),
    ]:
        ci = binomtest(k, 50).proportion_ci(confidence_level=0.95, method="wilson")
        assert (low, high) == pytest.approx((ci.low, ci.high), abs=1e-9)
    assert s.mean_score == pytest.approx(44 * 0.3 / 50)
    assert s.mean_time_s == 20.0
    assert math.isnan(s.agree_rate)


def test_worst_worlds_put_failures_first() -> None:
    runs = [_run(1, "success", 0.4), _run(2, "collision", 0.0), _run(3, "success", 0.2)]
    assert worst_worlds(runs, "dwa", 2) == [2, 3]


def _row(plant: str, reason: str, frechet: float) -> RunRecord:
    metrics = Metrics(
        d_trav_m=10.0,
        e_rg_m=0.9,
        d_min_m=1.0,
        clearance_min_m=0.5,
        reached=reason == "reached",
        collided=reason == "collision",
        time_to_goal_s=12.0 if reason == "reached" else math.nan,
        steps=1200,
        sim_time_s=12.0,
    )
    return RunRecord(
        scenario="BARN-2",
        planner="dwa",
        plant=plant,
        reason=reason,
        message="",
        metrics=metrics,
        wall_time_s=1.0,
        frechet_to_ideal_m=frechet,
        pair_key="p",
        run_hash=f"{plant}-{reason}",
    )


def test_physics_run_carries_its_verdict_and_can_fail() -> None:
    (world,) = load_barn_worlds(DATA, [2], "diffbot")
    ideal = _row("kinematic", "reached", math.nan)

    def judged(run: RunRecord) -> list[BarnRun]:
        a = Judged("kinematic", "reached", 12.0)
        b = Judged(run.plant, run.reason, run.number("time_to_goal_s"))
        frechet = run.frechet_to_ideal_m
        verdict = judge(a, b, deviation=(frechet, frechet))
        return judge_records([ideal, run], [world], {run.run_hash: verdict})

    same = judged(_row("bullet", "reached", 0.05))
    assert [(r.plant, r.agrees) for r in same] == [("bullet", True), ("kinematic", None)]
    far = judged(_row("bullet", "reached", 0.4))
    assert far[0].agrees is False
    assert "Fréchet 0.400 m" in far[0].agreement
    crashed = judged(_row("bullet", "collision", 0.05))
    assert crashed[0].agrees is False
    assert "outcome" in crashed[0].agreement
    assert crashed[0].outcome == "collision"
    assert crashed[0].score == 0.0


def test_bad_barn_configs_are_refused_in_one_line() -> None:
    for data, message in [
        ({"folder": "x", "planners": ["nope"]}, "unknown planner 'nope'"),
        ({"folder": "x", "sample": -1}, "sample: Input should be greater"),
        ({"folder": "x", "workers": 2}, "workers: unknown key"),
        ({}, "folder: Field required"),
    ]:
        with pytest.raises(JobConfigError, match=message) as info:
            make_config("barn", data)
        assert "\n" not in str(info.value)


@pytest.mark.slow
def test_export_writes_files_iapf_run_accepts(tmp_path: Path) -> None:
    out = tmp_path / "exported"
    assert main(["barn", str(DATA), "--worlds", "0,2", "--export", str(out)]) == 0
    files = sorted(out.glob("*.yaml"))
    assert [p.name for p in files] == ["barn_0.yaml", "barn_2.yaml"]
    robot = BarnConfig(folder=str(DATA)).robot
    assert load_scenario(out / "barn_2.yaml") == barn_scenario(DATA, 2, robot)
    run = ["run", str(out / "barn_2.yaml"), "--planner", "dwa", "--out", str(tmp_path / "r")]
    assert main(run) == 0
    assert (tmp_path / "r" / "summary.json").is_file()


def _hostile(tmp_path: Path) -> Path:
    folder = tmp_path / "BARN"
    (folder / "path_files").mkdir(parents=True)
    shutil.copy(DATA / "world_0.world", folder / "world_0.world")
    shutil.copy(DATA / "path_files" / "path_0.npy", folder / "path_files" / "path_0.npy")
    (folder / "world_1.world").write_text(
        '<?xml version="1.0"?><!DOCTYPE sdf [<!ENTITY x SYSTEM "file:///etc/passwd">]>'
        "<sdf><world><state>&x;</state></world></sdf>"
    )
    shutil.copy(DATA / "path_files" / "path_0.npy", folder / "path_files" / "path_1.npy")
    return folder


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--worlds", "0-5"], "world_1.world: a document type declaration"),
        (["--worlds", "7"], "none of these worlds is in the folder"),
        (["--worlds", "x"], "'x' is not N or A-B"),
        (["--sample", "5"], "only 2 worlds"),
        (["--robot", "nobody"], "unknown robot 'nobody'"),
    ],
)
def test_bad_input_exits_2_with_one_line_and_writes_nothing(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], args: list[str], message: str
) -> None:
    folder = _hostile(tmp_path)
    out = tmp_path / "out"
    argv = ["barn", str(folder), *args, "--out", str(out), "--plants", "kinematic"]
    assert main([*argv, "--workers", "0", "--quiet"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    assert message in err
    assert not out.exists()


def test_no_out_and_no_export_is_refused(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["barn", str(DATA)]) == 2
    assert "give --out" in capsys.readouterr().err


@pytest.mark.slow
def test_job_runs_resumes_and_reproduces(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    config = BarnConfig(folder=str(DATA), worlds="2", planners=("dwa",), plants=("kinematic",))
    out = tmp_path / "barn"
    done = barn(config, out, SerialFactory())
    assert done.report.total == 1
    (run,) = done.runs
    (world,) = done.worlds
    # The score is the challenge's, from the run's own time and the world's L.
    assert run.score == barn_score(run.success, run.time_s, world.optimal_length_m)
    with (out / "barn_worlds.csv").open() as fh:
        (row,) = list(csv.DictReader(fh))
    assert row["world"] == "2"
    assert row["dwa/kinematic outcome"] == run.outcome
    for name in ("barn.md", "barn_runs.csv", "barn_summary.csv", "index.html"):
        assert (out / name).is_file()
    assert "dwa (published)" in (out / "barn.md").read_text()
    again = barn(config, out, SerialFactory())
    assert (again.report.skipped, again.runs) == (1, done.runs)
    capsys.readouterr()
    assert main(["reproduce", str(out)]) == 0
    assert capsys.readouterr().out.rstrip().endswith(": reproduced")
    assert default_out(out).is_dir()


def test_tables_and_figure_from_judged_runs(tmp_path: Path) -> None:
    from iapf.batch.barn_tables import write_barn_figure, write_barn_tables

    worlds = load_barn_worlds(DATA, [0, 2], "diffbot")
    runs = [_run(0, "success", 0.3), _run(2, "collision", 0.0)]
    summaries = summarize_barn(runs)
    written = write_barn_tables(tmp_path, runs, summaries, worlds)
    assert {p.name for p in written} == {
        "barn_runs.csv",
        "barn_summary.csv",
        "barn_worlds.csv",
        "barn.md",
    }
    with (tmp_path / "barn_worlds.csv").open() as fh:
        table = list(csv.DictReader(fh))
    assert [(r["world"], r["dwa/kinematic outcome"]) for r in table] == [
        ("0", "success"),
        ("2", "collision"),
    ]
    md = (tmp_path / "barn.md").read_text()
    assert "| dwa | kinematic | 2 | 0.50 [" in md
    assert "laser sensing" in md
    figure = write_barn_figure(tmp_path, runs)
    assert figure.stat().st_size > 1000


def test_barn_md_says_what_the_planners_saw() -> None:
    from iapf.batch.barn_tables import barn_markdown

    truth, lidar = barn_markdown([], 3), barn_markdown([], 3, "lidar")
    assert "given the map" in truth
    assert "laser" in lidar
    assert "given the map" not in lidar
