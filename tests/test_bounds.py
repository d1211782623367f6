"""Bounds that keep every run finite and every collision seen; regular input files only.

Each bound is shown refusing a value just past it and accepting one just inside,
and the obstacle-speed bound is shown to be what makes a fast obstacle's hit land
on a control step.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest

from iapf.core.errors import InputFileError
from iapf.sim.loop import Reason, simulate
from iapf.sim.plant import KinematicPlant
from iapf.world.robot import load_robot_file
from iapf.world.scenario import scenario_from_mapping
from iapf.world.settings import (
    MAX_CONTROL_STEPS,
    MAX_PHYSICS_SUBSTEPS,
    MAX_STUCK_WINDOW,
    MAX_TIME_LIMIT,
)
from iapf.world.yamlio import load_yaml_mapping


def _refusal(mapping: dict[str, Any]) -> InputFileError:
    with pytest.raises(InputFileError) as info:
        scenario_from_mapping(mapping, "s.yaml")
    return info.value


def test_control_steps_are_capped(valid_mapping: dict[str, Any]) -> None:
    limit = 100.0
    valid_mapping["simulation"] = {"time_limit": limit, "dt": limit / MAX_CONTROL_STEPS}
    # physics_dt follows, or the substep cap would speak first
    valid_mapping["physics"] = {"physics_dt": limit / MAX_CONTROL_STEPS}
    assert scenario_from_mapping(valid_mapping).simulation.time_limit == limit
    valid_mapping["simulation"]["dt"] = limit / MAX_CONTROL_STEPS / 1.01
    error = _refusal(valid_mapping)
    assert error.field == "simulation.dt"
    assert str(MAX_CONTROL_STEPS) in error.message


def test_physics_substeps_are_capped(valid_mapping: dict[str, Any]) -> None:
    limit = 100.0
    valid_mapping["simulation"] = {"time_limit": limit}
    valid_mapping["physics"] = {"physics_dt": limit / MAX_PHYSICS_SUBSTEPS}
    assert scenario_from_mapping(valid_mapping).physics.physics_dt > 0
    valid_mapping["physics"] = {"physics_dt": 1e-7}
    error = _refusal(valid_mapping)
    assert error.field == "physics.physics_dt"
    assert "substeps" in error.message


@pytest.mark.parametrize(
    ("field", "bound"), [("time_limit", MAX_TIME_LIMIT), ("stuck_window", MAX_STUCK_WINDOW)]
)
def test_time_limit_and_stuck_window_are_bounded(
    valid_mapping: dict[str, Any], field: str, bound: float
) -> None:
    valid_mapping["simulation"] = {field: bound, "dt": 1.0}
    valid_mapping["physics"] = {"physics_dt": 1.0}
    assert getattr(scenario_from_mapping(valid_mapping).simulation, field) == bound
    valid_mapping["simulation"][field] = 1e300
    assert _refusal(valid_mapping).field == f"simulation.{field}"


def _head_on(speed: float) -> dict[str, Any]:
    """An obstacle rushing at the robot along the start-goal line, dt = 0.1 s."""
    return {
        "name": "head-on",
        "start": {"x": 0.0, "y": 0.0},
        "goal": {"x": 10.0, "y": 0.0},
        "obstacles": [{"centre": [8.0, 0.0], "radius": 0.3, "velocity": [-speed, 0.0]}],
        "simulation": {"dt": 0.1, "time_limit": 30.0},
    }


def test_an_obstacle_fast_enough_to_jump_the_robot_is_refused() -> None:
    # radius 0.3 + footprint 0.2 = 0.5 m; robot top speed: v_max = 0.5 m/s (the
    # wheels allow 1 m/s); so at dt = 0.1 s the obstacle may move below 4.5 m/s
    error = _refusal(_head_on(4.5))
    assert error.field == "obstacles[0].velocity"
    assert "pass through each other" in error.message


def test_a_control_period_long_enough_to_step_over_an_obstacle_is_refused() -> None:
    mapping = _head_on(0.0)
    mapping["simulation"]["dt"] = 1.0  # 0.5 m/s for 1 s: not less than 0.5 m
    assert _refusal(mapping).field == "simulation.dt"
    mapping["controller"] = {"v_max": 0.4}
    assert scenario_from_mapping(mapping).simulation.dt == 1.0


def test_the_fastest_obstacle_allowed_is_seen_colliding() -> None:
    result = simulate(scenario_from_mapping(_head_on(4.45)), "tapf", KinematicPlant())
    assert result.reason is Reason.COLLISION


@pytest.mark.parametrize(
    ("spec", "field"),
    [
        ("wheel_radius: 0.5\n", "footprint_radius"),
        ("track: 0.5\n", "footprint_radius"),
        ("wheel_width: 0.2\n", "footprint_radius"),
        ("caster_radius: 0.06\n", "caster_radius"),
    ],
)
def test_robot_parts_must_lie_inside_the_footprint(tmp_path: Path, spec: str, field: str) -> None:
    path = tmp_path / "robot.yaml"
    path.write_text(spec, encoding="utf-8")
    with pytest.raises(InputFileError) as info:
        load_robot_file(path)
    assert info.value.field == field
    # the same parts fit a footprint large enough to hold them (with the laser above them)
    path.write_text(spec + "footprint_radius: 0.6\nlidar_z: 1.2\n", encoding="utf-8")
    assert load_robot_file(path).footprint_radius == 0.6


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="needs FIFOs")
def test_a_fifo_is_refused_without_blocking(tmp_path: Path) -> None:
    fifo = tmp_path / "scenario.yaml"
    os.mkfifo(fifo)
    # in a child process: a blocking open would hang it, and the timeout would say so
    code = f"from iapf.world.yamlio import load_yaml_mapping; load_yaml_mapping({str(fifo)!r})"
    done = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=60, check=False
    )
    assert "not a regular file: a FIFO" in done.stderr
    with pytest.raises(InputFileError, match="not a regular file"):
        load_yaml_mapping(fifo)


def test_a_folder_is_refused(tmp_path: Path) -> None:
    with pytest.raises(InputFileError, match="not a regular file: a folder"):
        load_yaml_mapping(tmp_path)
