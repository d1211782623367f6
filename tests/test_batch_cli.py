"""``iapf batch``: sources, exports, resume, and bad input as exit status 2."""

from __future__ import annotations

import csv
import json
import shutil
from pathlib import Path

import pytest

from iapf.batch import RunStore
from iapf.cli import main
from iapf.world.assets import scenarios_dir

FAST = ["--time-limit", "4", "--workers", "0", "--plants", "kinematic"]


@pytest.mark.slow
def test_random_sweep_batch_writes_everything_and_resumes(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "out"
    argv = ["batch", "--random", "3", "--seed", "4", *FAST, "--out", str(out),
            "--sweep", "xi=1.5,3", "--sweep", "r=1.5,2"]  # fmt: skip
    assert main(argv) == 0
    text = capsys.readouterr().out
    assert "24 runs: 24 done and 0 failed now, 0 already stored" in text
    assert "tapf" in text
    assert "iapf" in text
    assert "success [95% CI]" in text
    with (out / "runs.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == 24
    assert {r["sweep_xi"] for r in rows} == {"1.5", "3.0"}
    with (out / "summary.csv").open() as fh:
        summary = list(csv.DictReader(fh))
    assert {(s["planner"], s["plant"]) for s in summary} == {
        ("tapf", "kinematic"),
        ("iapf", "kinematic"),
    }
    assert (out / "figures" / "heatmap_r_xi.png").is_file()
    assert (out / "figures" / "success_vs_obstacles.png").is_file()
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["job"]["kind"] == "batch"
    assert manifest["job"]["config"]["sweep"] == ["xi=1.5,3", "r=1.5,2"]
    assert str(out) not in json.dumps(manifest["job"])  # the output folder is not recorded
    assert manifest["seeds"] == [4]

    assert main(argv) == 0
    assert "0 done and 0 failed now, 24 already stored" in capsys.readouterr().out


def test_scenario_folder_source(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    folder = tmp_path / "scenes"
    folder.mkdir()
    for name in ("en1.yaml", "en3.yaml"):
        shutil.copy(scenarios_dir() / name, folder / name)
    (folder / "notes.txt").write_text("not a scenario")
    out = tmp_path / "out"
    assert main(["batch", "--scenarios", str(folder), *FAST, "--planners", "iapf",
                 "--out", str(out), "--no-figures"]) == 0  # fmt: skip
    with (out / "runs.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    assert sorted(r["scenario"] for r in rows) == ["EN1", "EN3"]
    assert {r["seed"] for r in rows} == {"0"}


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        ([], "nothing to run"),
        (["--random", "2", "--sweep", "chi=1"], "unknown sweep parameter 'chi'"),
        (["--random", "2", "--sweep", "n=0.5"], "bad sweep value"),
        (["--random", "2", "--planners", "apf"], "unknown planner 'apf'"),
        (["--random", "2", "--plants", "gazebo"], "unknown plant 'gazebo'"),
        (["--random", "2", "--obstacles", "5-2"], "max_obstacles must be >= min_obstacles"),
        pytest.param(
            ["--random", "2", "--scheduler", "tcp://127.0.0.1:9", "--scheduler-timeout", "1"],
            "cannot reach the Dask scheduler",
            marks=pytest.mark.slow,  # waits for the connection to time out
        ),
        (["--scenarios", "/nonexistent/folder"], "not a folder"),
    ],
)
def test_bad_input_exits_2_and_keeps_the_store(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], extra: list[str], message: str
) -> None:
    out = tmp_path / "out"
    assert main(["batch", "--random", "1", *FAST, "--out", str(out), "--no-figures"]) == 0
    capsys.readouterr()
    argv = ["batch", "--out", str(out), "--plants", "kinematic", *extra]
    if "--scheduler" in extra:
        pytest.importorskip("distributed", reason="needs iapf[cluster]")
    else:
        argv += ["--workers", "0"]
    if "--plants" in extra:
        argv.remove("--plants")
        argv.remove("kinematic")
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith("iapf: error: ")
    assert message in err
    assert "Traceback" not in err
    with RunStore(out) as store:
        assert store.count() == 2
        assert {r.status for r in store.records()} == {"done"}


def test_sensing_truth_and_lidar_run_side_by_side(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    folder = tmp_path / "scenes"
    folder.mkdir()
    shutil.copy(scenarios_dir() / "en3.yaml", folder / "en3.yaml")
    out = tmp_path / "out"
    argv = ["batch", "--scenarios", str(folder), *FAST, "--planners", "iapf-robust",
            "--sensing", "truth,lidar", "--out", str(out)]  # fmt: skip
    assert main(argv) == 0
    text = capsys.readouterr().out
    assert "iapf-robust (lidar)" in text
    with (out / "summary.csv").open() as fh:
        summary = list(csv.DictReader(fh))
    assert [(s["planner"], s["sensing"]) for s in summary] == [
        ("iapf-robust", "lidar"),
        ("iapf-robust", "truth"),
    ]
    with (out / "runs.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == 2
    scans = sorted(r.get("lidar_scans", "") for r in rows)
    assert scans[0] == ""  # only the lidar run scanned
    assert float(scans[1]) > 10
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["job"]["config"]["sensing"] == ["truth", "lidar"]


def test_an_unknown_sensing_exits_2(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    argv = ["batch", "--random", "1", *FAST, "--sensing", "truth,sonar", "--out", str(tmp_path)]
    with pytest.raises(SystemExit) as exc:
        main(argv)
    assert exc.value.code == 2
    assert "sonar" in capsys.readouterr().err
