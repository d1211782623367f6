"""Every job judges: ``iapf batch`` writes the verdict columns for each physics run."""

from __future__ import annotations

import csv
import shutil
from pathlib import Path

import pytest

from iapf.cli import main
from iapf.world.assets import scenarios_dir

pytestmark = [pytest.mark.slow, pytest.mark.physics, pytest.mark.mujoco]
pytest.importorskip("pybullet")
pytest.importorskip("mujoco")


def test_batch_on_en3_with_slippery_wheels_reports_both_engines_disagreeing(
    tmp_path: Path,
) -> None:
    folder = tmp_path / "scenes"
    folder.mkdir()
    shutil.copy(scenarios_dir() / "en3.yaml", folder / "en3.yaml")
    out = tmp_path / "out"
    args = ["batch", "--scenarios", str(folder), "--planners", "iapf",
            "--plants", "kinematic,bullet,mujoco", "--sweep", "physics.wheel_friction=0.1,1",
            "--workers", "0", "--no-figures", "--quiet", "--out", str(out)]  # fmt: skip
    assert main(args) == 0
    with (out / "runs.csv").open(encoding="utf-8") as fh:
        rows = {
            (r["plant"], float(r["sweep_physics.wheel_friction"])): r for r in csv.DictReader(fh)
        }
    for engine in ("bullet", "mujoco"):
        slippery = rows[(engine, 0.1)]
        assert slippery["agrees"] == "false"
        # The wheels slip and the robot falls behind its twin (3.8-4.2 s late in EN3;
        # MuJoCo also drifts wider, Fréchet 0.16 m, Bullet 0.09 m).
        assert "timing" in slippery["agreement"].split("+")
        assert "time-aligned RMS" in slippery["agreement_why"]
        assert "slip peak" in slippery["agreement_why"]
        grip = rows[(engine, 1.0)]
        assert grip["agrees"] == "true"
        assert grip["agreement"] == "agrees"
    for friction in (0.1, 1.0):  # the ideal run is the reference, not judged
        assert rows[("kinematic", friction)]["agreement"] == ""
    with (out / "summary.csv").open(encoding="utf-8") as fh:
        summary = {r["plant"]: r for r in csv.DictReader(fh)}
    for engine in ("bullet", "mujoco"):
        counts = (summary[engine][k] for k in ("agreeing", "ties", "disagreeing"))
        assert tuple(counts) == ("1", "0", "1")
