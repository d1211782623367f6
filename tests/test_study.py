"""``iapf study``: stratified scenes, applicability, shortest paths, the table."""

from __future__ import annotations

import csv
import math
from pathlib import Path

import pytest

from iapf.batch.scenes import SceneConfig
from iapf.batch.study import (
    TUNING_SEEDS,
    StudyConfig,
    applies,
    shortest_path_length,
    study_scenes,
    study_specs,
)
from iapf.cli import main
from iapf.world.scenario import Goal, Obstacle, Pose, resolve_scenario


def test_scenes_are_stratified_by_count_and_reporting_seeds_are_fresh() -> None:
    cfg = StudyConfig(scenes_per_count=2, max_obstacles=4)
    scenes = study_scenes(cfg)
    assert [len(s.obstacles) for s in scenes] == [1, 1, 2, 2, 3, 3, 4, 4]
    tuned = {
        s.name
        for seed in TUNING_SEEDS
        for s in study_scenes(StudyConfig(seed=seed, scenes_per_count=2))
    }
    for seed in (2000, 3000):  # the reported ranges
        reported = study_scenes(StudyConfig(seed=seed, scenes_per_count=2))
        assert not {s.name for s in reported} & tuned
    assert all(0.2 <= o.radius <= 1.0 for s in scenes for o in s.obstacles)


def test_navigation_function_is_left_out_where_it_does_not_apply() -> None:
    assert applies("navigation-function", resolve_scenario("EN1"))
    assert not applies("navigation-function", resolve_scenario("EN5"))  # moving
    assert applies("dwa", resolve_scenario("EN5"))
    specs = study_specs([resolve_scenario("EN5")], ["dwa", "navigation-function"], ["kinematic"], 0)
    assert [s.planner for s in specs] == ["dwa"]


def test_shortest_path_is_straight_in_free_space_and_longer_round_an_obstacle() -> None:
    cfg = SceneConfig()
    base = resolve_scenario("EN1").model_copy(
        update={"start": Pose(x=1.0, y=5.0), "goal": Goal(x=9.0, y=5.0)}
    )
    free = base.model_copy(update={"obstacles": ()})
    assert shortest_path_length(free, cfg) == pytest.approx(8.0, abs=0.02)
    blocked = base.model_copy(update={"obstacles": (Obstacle(centre=(5.0, 5.0), radius=1.0),)})
    length = shortest_path_length(blocked, cfg)
    # Round a disc of radius 1.2 (obstacle + footprint): tangents plus an arc.
    tangent = math.sqrt(4.0**2 - 1.2**2)
    exact = 2.0 * tangent + 1.2 * (math.pi - 2.0 * math.acos(1.2 / 4.0))
    assert length > 8.2
    assert length == pytest.approx(exact, rel=0.03)
    wall = base.model_copy(
        update={
            "obstacles": tuple(Obstacle(centre=(5.0, y), radius=0.5) for y in range(0, 11)),
            "allow_overlap": True,
        }
    )
    assert shortest_path_length(wall, cfg) == math.inf


def test_study_command_writes_the_table(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "study"
    args = ["study", "--out", str(out), "--scenes-per-count", "1", "--max-obstacles", "2"]
    args += ["--plants", "kinematic", "--planners", "iapf-robust,tapf", "--workers", "0"]
    assert main(args) == 0
    table = capsys.readouterr().out
    assert "| iapf-robust | kinematic | 2 |" in table
    rows = list(csv.DictReader((out / "study.csv").open()))
    assert {r["planner"] for r in rows} == {"iapf-robust", "tapf"}
    assert all(float(r["path_ratio_median"]) >= 0.99 for r in rows if r["successes"] != "0")
    by_count = list(csv.DictReader((out / "study_by_count.csv").open()))
    assert sorted({r["obstacles"] for r in by_count}) == ["1", "2"]
    assert (out / "success_vs_obstacles.png").is_file()
    # Resumable: a second run reuses every stored run.
    assert main(args) == 0
    assert "(4 already stored" in capsys.readouterr().err


def test_study_refuses_an_unknown_planner(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exc:
        main(["study", "--out", "x", "--planners", "nope"])
    assert exc.value.code == 2


def test_study_under_truth_and_lidar_keeps_them_apart(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "study"
    args = ["study", "--out", str(out), "--scenes-per-count", "1", "--max-obstacles", "1"]
    args += ["--plants", "kinematic", "--planners", "iapf-robust", "--workers", "0"]
    assert main([*args, "--sensing", "truth,lidar"]) == 0
    table = capsys.readouterr().out
    assert "| iapf-robust | kinematic | 1 |" in table
    assert "| iapf-robust (lidar) | kinematic | 1 |" in table
    rows = list(csv.DictReader((out / "study.csv").open()))
    assert sorted(r["sensing"] for r in rows) == ["lidar", "truth"]
