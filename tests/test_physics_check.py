"""The evaluation's ideal-vs-physics verdicts: every plant pair judged, disagreements named."""

from __future__ import annotations

import csv
from pathlib import Path

import pytest
import yaml

from iapf.jobs.config import EvaluateConfig
from iapf.jobs.evaluate import evaluate
from iapf.world.assets import scenarios_dir

pytestmark = [pytest.mark.slow, pytest.mark.physics]


def _scene(tmp_path: Path, name: str, wheel_friction: float | None) -> Path:
    data = yaml.safe_load((scenarios_dir() / "en1.yaml").read_text(encoding="utf-8"))
    data["name"] = name
    if wheel_friction is not None:
        data.setdefault("physics", {})["wheel_friction"] = wheel_friction
    path = tmp_path / f"{name}.yaml"
    path.write_text(yaml.safe_dump(data), encoding="utf-8")
    return path


def test_slippery_wheels_are_reported_as_disagreeing_and_the_default_agrees(
    tmp_path: Path,
) -> None:
    config = EvaluateConfig(
        scenarios=(
            str(_scene(tmp_path, "grip", None)),
            str(_scene(tmp_path, "slippery", 0.1)),
        ),
        planners=("iapf",),
        plants=("kinematic", "bullet", "mujoco"),
        figures=False,
    )
    out = tmp_path / "out"
    evaluate(config, out, workers=0)
    rows = {(r["scenario"], r["plant"]): r for r in csv.DictReader((out / "runs.csv").open())}
    assert rows[("grip", "bullet")]["agrees"] == "true"
    assert rows[("grip", "mujoco")]["agrees"] == "true"
    assert rows[("grip", "kinematic")]["agrees"] == ""  # the ideal run is the reference
    assert rows[("slippery", "bullet")]["agrees"] == "false"
    # The wheels slip and the robot falls behind its twin (timing; its path stays
    # within 0.1 m in Bullet).
    assert "timing" in rows[("slippery", "bullet")]["agreement"]
    assert "time-aligned RMS" in rows[("slippery", "bullet")]["agreement_why"]
    text = (out / "ideal_vs_physics.md").read_text(encoding="utf-8")
    assert "bullet ↔ mujoco" in text  # engine against engine, not only against the ideal
    disagreements = text.split("## Pairs that disagree")[1]
    assert "slippery iapf kinematic ↔ bullet" in disagreements
    assert "grip iapf kinematic ↔ bullet" not in disagreements
