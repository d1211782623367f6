"""A lone obstacle crossing the robot's path, through the real command line.

The robot drives from (0, 5) to (10, 5) at up to 0.5 m/s; one obstacle of radius 0.5 m
crosses the start-goal line at x = 5, upward or downward, at 0.1-0.5 m/s, its centre on
the line at a chosen time: before, as, or after the robot gets there (about 10 s).
``iapf-robust`` used to pass in front of such an obstacle, on the smaller turn round
its swept capsule, and then run ahead of it along its direction of motion until the
loop declared the run ``stuck``. Each scene is written as YAML and run with
``iapf run FILE --planner iapf-robust --check`` through :func:`iapf.cli.main`.
"""

from __future__ import annotations

import json
import math
import tempfile
from pathlib import Path
from typing import Any

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from iapf.cli import main
from iapf.core.clearance import build_geometry
from iapf.planners.robust import blocking_side
from iapf.sim.loop import simulate
from iapf.sim.registry import make_planner, make_plant
from iapf.world.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[2]
CROSSING = ROOT / "scenarios" / "extra" / "crossing.yaml"

#: Robot at x = 5 after about 10 s; the obstacle's centre crosses y = 5 at these times [s].
EARLY, ON_TIME, LATE = 6.0, 10.0, 14.0


def crossing_yaml(
    speed: float, upward: bool, arrival: float, at: float = 5.0, radius: float = 0.5
) -> str:
    """The scene: the obstacle's centre on the start-goal line at x = ``at`` after
    ``arrival`` seconds."""
    sign = 1.0 if upward else -1.0
    y0 = 5.0 - sign * speed * arrival
    return (
        f"name: crossing-{speed}-{'up' if upward else 'down'}-{arrival}\n"
        "start: {x: 0.0, y: 5.0, theta: 0.0}\n"
        "goal: {x: 10.0, y: 5.0}\n"
        "obstacles:\n"
        f"  - {{centre: [{at!r}, {y0!r}], radius: {radius!r}, velocity: [0.0, {sign * speed!r}]}}\n"
        "robot: diffbot\n"
    )


def run_robust(tmp_path: Path, scene: Path, plant: str = "kinematic") -> tuple[int, dict[str, Any]]:
    """``iapf run SCENE --planner iapf-robust --check``: the exit status and summary.json."""
    out = tmp_path / "run"
    args = ["run", str(scene), "--planner", "iapf-robust", "--plant", plant, "--out", str(out)]
    status = main([*args, "--check"])
    return status, json.loads((out / "summary.json").read_text())


def test_a_crossing_obstacle_is_judged_where_it_will_be_once_outrun() -> None:
    """Below the line, its capsule's upper end across it: the smaller turn is over the
    top (-1, obstacle on the right), in front of it when it moves up. The robot covers
    2 m over the 4 s sweep (0.5 m/s)."""
    goal = (10.0, 0.0)

    def side(sweep: tuple[float, float], reach: float = 2.0) -> int:
        geo = build_geometry([(5.0, -0.6)], [0.5], 0.2, 0.05, (0.3, 1.0), goal, [sweep])
        return blocking_side(0.0, 0.0, goal, geo, 0, reach)

    assert side((0.0, 0.0)) == -1  # still: over the top, the smaller turn
    assert side((0.0, 0.8)) == 1  # up at 0.4 of the robot's speed: below, behind it
    assert side((0.0, 0.8), reach=math.inf) == -1  # taken as swept: in front, over the top
    assert side((0.0, 0.2)) == -1  # up at 0.1 of it, barely across: in front, outrun
    assert side((0.0, 2.0)) == 1  # as fast as the robot: never outrun, behind it
    assert side((0.0, -0.8)) == -1  # crossing downward: over the top, behind it
    assert side((-0.8, 0.0)) == -1  # head-on, nothing across: the smaller turn


def test_the_reported_crossing_scene_is_reached_without_contact(tmp_path: Path) -> None:
    status, summary = run_robust(tmp_path, CROSSING)
    assert (status, summary["reason"]) == (0, "reached"), summary["message"]
    assert not summary["metrics"]["collided"]
    assert summary["metrics"]["clearance_min_m"] > 0.0


def test_the_crossing_scene_ends_stuck_when_the_robot_passes_in_front() -> None:
    """The check can say no: with the obstacle taken as it is swept (an infinite
    reach: nothing to outrun), the scene ends as reported, the robot running ahead of
    the obstacle along its motion."""
    scene = load_scenario(CROSSING)
    planner = make_planner("iapf-robust", scene)
    planner.reach = planner.escape.reach = math.inf
    result = simulate(scene, planner, make_plant("kinematic"))
    assert result.reason.value == "stuck"
    assert max(result.trajectory.y) > 8.0  # it ran ahead along +y, the obstacle's way


@pytest.mark.slow
@pytest.mark.parametrize("arrival", [EARLY, ON_TIME, LATE])
@pytest.mark.parametrize("upward", [True, False], ids=["from-below", "from-above"])
@pytest.mark.parametrize("speed", [0.1, 0.2, 0.3, 0.4, 0.5])
def test_a_crossing_obstacle_is_passed_at_any_slow_speed_side_and_timing(
    tmp_path: Path, speed: float, upward: bool, arrival: float
) -> None:
    scene = tmp_path / "crossing.yaml"
    scene.write_text(crossing_yaml(speed, upward, arrival))
    status, summary = run_robust(tmp_path, scene)
    assert (status, summary["reason"]) == (0, "reached"), summary["message"]
    assert not summary["metrics"]["collided"]


@pytest.mark.slow
@settings(max_examples=24)
@given(
    speed=st.floats(0.1, 0.5),
    upward=st.booleans(),
    lateness=st.floats(-0.5, 0.5),
    at=st.floats(3.0, 7.0),
    radius=st.floats(0.3, 0.8),
)
def test_any_lone_slow_crossing_is_passed_wherever_and_whenever_it_crosses(
    speed: float, upward: bool, lateness: float, at: float, radius: float
) -> None:
    """Crossing anywhere from x = 3 to 7, radius 0.3-0.8 m, its centre on the line up to
    half the robot's arrival time (about 2 s a metre) early or late."""
    arrival = 2.0 * at * (1.0 + lateness)
    with tempfile.TemporaryDirectory() as folder:
        scene = Path(folder) / "crossing.yaml"
        scene.write_text(crossing_yaml(speed, upward, arrival, at, radius))
        status, summary = run_robust(Path(folder), scene)
    assert (status, summary["reason"]) == (0, "reached"), summary["message"]
    assert not summary["metrics"]["collided"]


@pytest.mark.slow
@pytest.mark.physics
def test_the_crossing_scene_is_reached_on_bullet(tmp_path: Path) -> None:
    pytest.importorskip("pybullet")
    status, summary = run_robust(tmp_path, CROSSING, "bullet")
    assert (status, summary["reason"]) == (0, "reached"), summary["message"]
    assert not summary["metrics"]["collided"]
