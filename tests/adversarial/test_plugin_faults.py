"""Plug-ins that exit, raise or lie are contained as recorded runs.

Each plug-in is an installed distribution on ``PYTHONPATH`` (a ``*.dist-info`` folder
with its entry points), run through ``iapf run`` in a fresh process.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

TOYS = """
import math
import sys

from iapf.api import NoParams, PlannerDeclaration
from iapf.sim.plant import KinematicPlant


class _Planner:
    output = "command"

    def __init__(self, name, how):
        self.name, self.how = name, how

    def command(self, pose, goal, obstacles):
        if pose.t > 0.5:
            if self.how == "exit":
                sys.exit(0)
            raise ValueError("the planner broke")
        return (0.5, 0.0)


EXITS = PlannerDeclaration("exits", lambda context: _Planner("exits", "exit"), NoParams, "command")
RAISES = PlannerDeclaration(
    "raises", lambda context: _Planner("raises", "raise"), NoParams, "command"
)


class _Plant(KinematicPlant):
    def __init__(self, name, how):
        super().__init__()
        self.name, self.how = name, how

    def step(self, command, dt):
        if self.how == "stall":  # neither the robot nor its clock moves
            return self.start
        state = super().step(command, dt)
        if self.how == "nan":
            return state._replace(t=math.nan)
        if self.how == "raise":
            raise RuntimeError("the plant broke")
        if self.how == "lies":  # its odometry says the robot is at the goal
            return state._replace(sensed=(self.goal[0], self.goal[1], state.theta))
        return state

    def reset(self, scenario):
        self.goal = (scenario.goal.x, scenario.goal.y)
        state = super().reset(scenario)
        self.start = state
        if self.how == "lies":
            return state._replace(sensed=(self.goal[0], self.goal[1], state.theta))
        return state


def stall():
    return _Plant("stall", "stall")


def nan_time():
    return _Plant("nan-time", "nan")


def breaks():
    return _Plant("breaks", "raise")


def lies():
    return _Plant("lies", "lies")
"""

ENTRY_POINTS = """[iapf.planners]
exits = toy_faults:EXITS
raises = toy_faults:RAISES

[iapf.plants]
stall = toy_faults:stall
nan-time = toy_faults:nan_time
breaks = toy_faults:breaks
lies = toy_faults:lies
"""


@pytest.fixture(scope="module")
def site(tmp_path_factory: pytest.TempPathFactory) -> Path:
    root = tmp_path_factory.mktemp("site")
    info = root / "toy_faults-1.0.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: toy-faults\nVersion: 1.0\n")
    (info / "entry_points.txt").write_text(ENTRY_POINTS)
    (root / "toy_faults.py").write_text(TOYS)
    return root


def _run(site: Path, out: Path, *args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "iapf", "run", "EN1", *args, "--out", str(out)],
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
        env={**os.environ, "PYTHONPATH": str(site), "MPLBACKEND": "Agg"},
    )


def _summary(out: Path) -> dict[str, object]:
    return dict(json.loads((out / "summary.json").read_text(encoding="utf-8")))


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (("--planner", "exits"), "planner 'exits' raised SystemExit"),
        (("--planner", "raises"), "planner 'raises' raised ValueError: the planner broke"),
        (("--plant", "breaks"), "plant 'breaks' raised RuntimeError: the plant broke"),
        (("--plant", "stall"), "its time does not advance"),
        (("--plant", "nan-time"), ""),
    ],
)
def test_a_faulty_plugin_ends_its_run_as_a_recorded_fault(
    site: Path, tmp_path: Path, args: tuple[str, ...], message: str
) -> None:
    done = _run(site, tmp_path / "o", *args, "--check")
    assert "Traceback" not in done.stderr, done.stderr
    assert done.returncode == 1, done.stderr  # --check: the goal was not reached
    summary = _summary(tmp_path / "o")
    assert summary["reason"] == "fault"
    assert message in str(summary["message"])
    assert (tmp_path / "o" / "manifest.json").is_file()


def test_the_outcome_is_judged_on_the_true_pose_with_the_sensed_one_beside(
    site: Path, tmp_path: Path
) -> None:
    done = _run(site, tmp_path / "o", "--plant", "lies")
    assert done.returncode == 0, done.stderr
    summary = _summary(tmp_path / "o")
    assert summary["reason"] != "reached"  # its sensor says "at the goal"; it is not
    assert "sensed 0 m" in str(summary["message"])
    assert "true pose" in str(summary["message"])


def test_an_honest_plugin_plant_still_reaches_the_goal(site: Path, tmp_path: Path) -> None:
    # the same harness with a plant that does not lie: reached, so the checks can say yes
    done = _run(site, tmp_path / "o", "--plant", "kinematic", "--check")
    assert done.returncode == 0, done.stderr
    assert _summary(tmp_path / "o")["reason"] == "reached"
