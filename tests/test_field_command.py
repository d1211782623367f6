"""``iapf field SCENARIO --planner P``: the map is written and the traps are listed."""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest
import yaml
from scenes import TAPF_GNRON

from iapf.cli import main


def expected_gnron_x() -> float:
    """x of the TAPF minimum beyond the goal on the axis (Eq. 1-2), by brute force."""
    x = np.linspace(10.0, 12.0, 2_000_001)
    s = x - 8.8
    u = x - 10.0
    u = 0.5 * 2.0 * u * u + np.where(s <= 2.0, 0.5 * 20.0 * (1.0 / s - 0.5) ** 2, 0.0)
    return float(x[np.argmin(u)])


@pytest.fixture
def gnron_file(tmp_path: Path) -> Path:
    path = tmp_path / "gnron.yaml"
    path.write_text(yaml.safe_dump(TAPF_GNRON), encoding="utf-8")
    return path


def test_lists_the_gnron_minimum(
    gnron_file: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out_dir = tmp_path / "maps"
    status = main(["field", str(gnron_file), "--planner", "tapf", "--out", str(out_dir)])
    out = capsys.readouterr().out
    assert status == 0
    assert "TRAPS" in out
    assert "local minima other than the goal: 1" in out
    assert "stationary points that are not minima: 1" in out
    row = re.search(r"^\s+M1\s+(\S+)\s+(\S+)\s+(\S+)\s+(\S+)\s+(\S+)\s+minimum / gnron$", out, re.M)
    assert row is not None, out
    x, y, _, _, to_goal = (float(v) for v in row.groups())
    assert x == pytest.approx(expected_gnron_x(), abs=2e-3)
    assert y == pytest.approx(5.0, abs=2e-3)
    assert to_goal == pytest.approx(x - 10.0, abs=2e-3)
    assert to_goal > 0.1
    assert re.search(r"^\s+S1\s.*saddle / sarog$", out, re.M), out
    png = out_dir / "field_GNRON-T_tapf.png"
    assert png.is_file()
    assert png.stat().st_size > 10_000
    assert f"wrote {png}" in out


def test_json_output(gnron_file: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    status = main(["field", str(gnron_file), "--planner", "tapf", "--out", str(tmp_path), "--json"])
    assert status == 0
    data = json.loads(capsys.readouterr().out)
    assert data["scenario"] == "GNRON-T"
    assert data["planner"] == "tapf"
    assert data["t"] == 0.0
    (m,) = data["minima"]
    assert m["kind"] == "minimum"
    assert m["cause"] == "gnron"
    assert m["x"] == pytest.approx(expected_gnron_x(), abs=1e-4)
    assert m["goal_distance"] > 0.1
    assert m["clearance"] > 0.0
    assert [s["kind"] for s in data["stationary"]] == ["saddle"]
    assert Path(data["figure"]).is_file()


def test_bundled_name_and_default_out(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.chdir(tmp_path)
    assert main(["field", "EN1", "--planner", "tapf"]) == 0
    out = capsys.readouterr().out
    assert (tmp_path / "field_EN1_tapf.png").is_file()
    assert out.startswith("EN1 tapf at t = 0 s")


def test_free_scene_reports_no_minima(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    free = {k: v for k, v in TAPF_GNRON.items() if k != "obstacles"} | {"name": "FREE"}
    path = tmp_path / "free.yaml"
    path.write_text(yaml.safe_dump(free), encoding="utf-8")
    assert main(["field", str(path), "--planner", "tapf", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "no local minima" in out
    assert "local minima other than the goal: none" in out
    assert "stationary points that are not minima: none" in out


def test_time_places_moving_obstacles(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    moving = dict(TAPF_GNRON)
    moving["obstacles"] = [{"centre": [8.8, 5.0], "radius": 0.5, "velocity": [0.0, 0.1]}]
    path = tmp_path / "moving.yaml"
    path.write_text(yaml.safe_dump(moving), encoding="utf-8")
    ys = []
    for t in ("0", "5"):
        args = ["field", str(path), "--planner", "tapf", "--out", str(tmp_path), "--json"]
        assert main([*args, "--time", t]) == 0
        (m,) = json.loads(capsys.readouterr().out)["minima"]
        ys.append(m["y"])
    assert ys[0] == pytest.approx(5.0, abs=1e-6)
    assert ys[1] < 4.95  # the obstacle moved up by 0.5 m and pushes the minimum down


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["field", "NOPE"], "not a bundled scenario name"),
        (["field", "EN1", "--time", "-1"], "--time"),
        (["field", "EN1", "--time", "nan"], "--time"),
        (["field", "EN1", "--resolution", "0"], "--resolution"),
    ],
)
def test_bad_input_exits_2(
    argv: list[str], message: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main([*argv, "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert message in err
    assert "Traceback" not in err
    assert not list(tmp_path.glob("*.png"))


def test_unknown_planner_is_a_usage_error(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["field", "EN1", "--planner", "nope", "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "unknown planner 'nope'" in err
    assert len(err.strip().splitlines()) == 1
