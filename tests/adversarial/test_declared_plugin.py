"""A planner plug-in declares itself, and every command reads the declaration.

Two planners in one fake installed distribution (a ``*.dist-info`` folder on
``PYTHONPATH``), each with a parameter class and importing only ``iapf.api``:
``pull``, a force planner that declares a field to map, and ``steer``, a command
planner that declares none. With no edit to the package, the scenario's
``planners:`` section and ``--sweep`` set their parameters, ``iapf field`` maps
``pull`` and refuses ``steer``, and ``evaluate`` maps ``pull`` and skips ``steer``.
"""

from __future__ import annotations

import csv
import subprocess
from pathlib import Path

import pytest
from clirun import iapf, one_line, plugin_site

pytestmark = pytest.mark.slow  # each test starts iapf in fresh processes (~5-15 s)

PLUGIN = '''
import math
from typing import ClassVar

import numpy as np
from pydantic.dataclasses import dataclass

from iapf.api import STRICT, Command, Offers, PlannerDeclaration, param


@dataclass(frozen=True, config=STRICT)
class PullParams:
    gain: float = param(1.0, "1/s", "Attraction gain: U = gain |q - goal|^2 / 2", gt=0)


class Pull:
    """A bare attractive field (no obstacles): U = gain |q - goal|^2 / 2."""

    name = "pull"
    output: ClassVar[str] = "force"

    def __init__(self, gain):
        self.gain = gain

    def force(self, x, y, goal, obstacles):
        return self.gain * (goal[0] - x), self.gain * (goal[1] - y)

    def evaluate(self, points, goal, obstacles):
        d = np.asarray(points, dtype=float) - np.asarray(goal, dtype=float)

        class Sample:
            potential = 0.5 * self.gain * (d**2).sum(axis=1)
            force = -self.gain * d

        return Sample()


@dataclass(frozen=True, config=STRICT)
class SteerParams:
    speed: float = param(0.2, "m/s", "Forward speed while heading for the goal", gt=0, le=1)


class Steer:
    name = "steer"
    output: ClassVar[str] = "command"

    def __init__(self, speed):
        self.speed = speed

    def command(self, pose, goal, obstacles):
        heading = math.atan2(goal[1] - pose.y, goal[0] - pose.x)
        turn = math.atan2(math.sin(heading - pose.theta), math.cos(heading - pose.theta))
        return Command(self.speed, 2.0 * turn)


PULL = PlannerDeclaration(
    "pull", lambda c: Pull(c.params.gain), PullParams, "force", Offers(field=True), "A pull."
)
STEER = PlannerDeclaration(
    "steer", lambda c: Steer(c.params.speed), SteerParams, "command", Offers(), "A steer."
)
'''

SCENE = """name: lane
start: {x: 0.0, y: 0.0, theta: 0.0}
goal: {x: 2.0, y: 0.0}
obstacles:
  - {centre: [1.0, 1.5], radius: 0.3}
simulation: {time_limit: 30.0}
planners:
"""


@pytest.fixture(scope="module")
def site(tmp_path_factory: pytest.TempPathFactory) -> Path:
    points = "pull = toy_declared:PULL\nsteer = toy_declared:STEER"
    root = tmp_path_factory.mktemp("declared-site") / "site"
    return plugin_site(root, "toy-declared", "toy_declared", PLUGIN, points)


def _iapf(site: Path, cwd: Path, *args: str) -> subprocess.CompletedProcess[str]:
    return iapf(list(args), cwd=cwd, env={"PYTHONPATH": str(site)})


def _scene(folder: Path, sections: str) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / "lane.yaml"
    path.write_text(SCENE + (sections or "  {}\n"), encoding="utf-8")
    return path


def _rows(path: Path) -> list[dict[str, str]]:
    with path.open(encoding="utf-8") as handle:
        return list(csv.DictReader(handle))


def test_the_yaml_section_sets_the_plugin_s_parameters(site: Path, tmp_path: Path) -> None:
    slow = _scene(tmp_path / "slow", "  steer: {speed: 0.2}\n")
    fast = _scene(tmp_path / "fast", "  steer: {speed: 0.4}\n")
    times = []
    for scene in (slow, fast):
        out = scene.parent / "o"
        done = _iapf(site, tmp_path, "batch", "--scenarios", str(scene.parent), "--planners",
                     "steer", "--plants", "kinematic", "--workers", "0", "--quiet",
                     "--out", str(out))  # fmt: skip
        assert done.returncode == 0, done.stderr
        (row,) = _rows(out / "runs.csv")
        assert row["reached"] == "true", row
        times.append(float(row["time_to_goal_s"]))
    # twice the speed, about half the time (2 m at 0.2 m/s is ~10 s)
    assert times[0] == pytest.approx(2.0 * times[1], rel=0.1)
    assert times[0] == pytest.approx(10.0, rel=0.1)


@pytest.mark.parametrize(
    ("section", "field", "says"),
    [
        ("  steer: {speed: -1.0}\n", "planners.steer.speed", "greater than 0"),
        ("  steer: {sped: 0.3}\n", "planners.steer.sped", "did you mean 'speed'?"),
        ("  steer: {speed: '0.3'}\n", "planners.steer.speed", "must be a valid number"),
        ("  steerr: {speed: 0.3}\n", "planners.steerr", "did you mean 'steer'?"),
    ],
)
def test_a_bad_section_is_one_line_naming_file_and_field(
    site: Path, tmp_path: Path, section: str, field: str, says: str
) -> None:
    scene = _scene(tmp_path / "bad", section)
    done = _iapf(site, tmp_path, "run", str(scene), "--planner", "steer", "--out", "o")
    assert done.returncode == 2, done.stderr
    line = one_line(done)
    assert f"{scene}: {field}: " in line
    assert says in line
    assert not (tmp_path / "o").exists()


def test_a_sweep_section_sets_the_plugin_s_parameters(site: Path, tmp_path: Path) -> None:
    scene = _scene(tmp_path / "s", "")
    out = tmp_path / "sweep"
    done = _iapf(site, tmp_path, "batch", "--scenarios", str(scene.parent), "--planners",
                 "steer,pull", "--plants", "kinematic", "--workers", "0", "--quiet",
                 "--sweep", "steer.speed=0.2,0.4", "--sweep", "gain=1,2",
                 "--out", str(out))  # fmt: skip
    assert done.returncode == 0, done.stderr
    rows = _rows(out / "runs.csv")
    steer = {
        float(r["sweep_steer.speed"]): float(r["time_to_goal_s"])
        for r in rows
        if r["planner"] == "steer"
    }
    assert set(steer) == {0.2, 0.4}  # and two runs only: the bare gain is pull's, not steer's
    assert len([r for r in rows if r["planner"] == "steer"]) == 2
    assert steer[0.2] == pytest.approx(2.0 * steer[0.4], rel=0.1)
    pull = [r for r in rows if r["planner"] == "pull"]
    assert sorted(float(r["sweep_gain"]) for r in pull) == [1.0, 2.0]
    assert all(r["sweep_steer.speed"] == "" for r in pull)
    refused = _iapf(site, tmp_path, "batch", "--scenarios", str(scene.parent), "--planners",
                    "steer", "--plants", "kinematic", "--sweep", "steer.speed=2",
                    "--out", str(tmp_path / "no"))  # fmt: skip
    assert refused.returncode == 2
    assert "planners.steer.speed" in refused.stderr


def test_iapf_field_maps_or_refuses_by_the_declaration(site: Path, tmp_path: Path) -> None:
    scene = _scene(tmp_path / "f", "")
    mapped = _iapf(site, tmp_path, "field", str(scene), "--planner", "pull", "--out", "maps")
    assert mapped.returncode == 0, mapped.stderr
    assert (tmp_path / "maps" / "field_lane_pull.png").stat().st_size > 0
    refused = _iapf(site, tmp_path, "field", str(scene), "--planner", "steer", "--out", "maps")
    assert refused.returncode == 2
    line = one_line(refused)
    assert "planner 'steer' declares no potential field to map" in line
    assert "pull" in line.split("planners that do:")[1]
    assert not (tmp_path / "maps" / "field_lane_steer.png").exists()


def test_evaluate_maps_or_skips_by_the_declaration(site: Path, tmp_path: Path) -> None:
    scene = _scene(tmp_path / "e", "  pull: {gain: 2.0}\n")
    out = tmp_path / "eval"
    done = _iapf(site, tmp_path, "evaluate", "--scenario", str(scene), "--planners", "pull,steer",
                 "--plants", "kinematic", "--workers", "0", "--quiet",
                 "--out", str(out))  # fmt: skip
    assert done.returncode == 0, done.stderr
    maps = [p.name for p in (out / "figures").glob("field_*.png")]
    assert len(maps) == 1
    assert maps[0].startswith("field_lane")
    assert maps[0].endswith("_pull.png")
    runs = {r["planner"]: r for r in _rows(out / "runs.csv")}
    assert set(runs) == {"pull", "steer"}
