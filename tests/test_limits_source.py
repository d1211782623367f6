"""Command limits live in the robot spec: every planner that rolls out commands plans
with the spec's limits (``RobotSpec.motion``), and those are the limits the command
limiter then applies, so a planned command is one the robot follows unchanged."""

from __future__ import annotations

import dataclasses
import itertools
from typing import Any

import numpy as np
import pytest

from iapf.core.numerics import ARRAY
from iapf.core.shield import Motion
from iapf.planners import dwa
from iapf.sim.limits import CommandLimits
from iapf.sim.registry import make_planner
from iapf.world.scenario import Scenario, scenario_from_mapping


def _scene(robot: str, **controller: float) -> Scenario:
    return scenario_from_mapping(
        {
            "name": "limits",
            "robot": robot,
            "start": {"x": 0.0, "y": 0.0, "theta": 0.0},
            "goal": {"x": 6.0, "y": 0.0},
            "obstacles": [{"centre": [3.0, 0.6], "radius": 0.2}],
            "controller": controller,
        }
    )


def _limits_of(name: str, scenario: Scenario) -> Motion:
    planner: Any = make_planner(name, scenario)
    if name == "dwa":
        return planner.motion  # type: ignore[no-any-return]
    if name in ("iapf-robust", "route-iapf"):
        return planner.shield.motion  # type: ignore[no-any-return]
    return planner.dwa.motion  # type: ignore[no-any-return]


PLANNERS = ("dwa", "iapf-robust", "route-iapf", "route-dwa")


@pytest.mark.parametrize("planner", PLANNERS)
@pytest.mark.parametrize("robot", ["diffbot", "jackal", "turtlebot3_burger"])
def test_each_planner_plans_with_the_robot_specs_limits(planner: str, robot: str) -> None:
    scenario = _scene(robot, v_max=5.0, omega_max=9.0)  # the controller asks for more
    spec = scenario.robot
    limits = _limits_of(planner, scenario)
    # The controller's cap is above everything: the spec's limits bind.
    assert limits.v_max == min(spec.v_max, spec.max_wheel_speed * spec.wheel_radius)
    assert limits.omega_max == spec.omega_max
    assert (limits.a_max, limits.alpha_max) == (spec.a_max, spec.alpha_max)
    assert limits.half_track == pytest.approx(0.5 * spec.track * spec.track_multiplier)


@pytest.mark.parametrize("planner", PLANNERS)
def test_a_slower_controller_caps_the_planners_too(planner: str) -> None:
    limits = _limits_of(planner, _scene("jackal", v_max=0.7, omega_max=1.5))
    assert (limits.v_max, limits.omega_max) == (0.7, 1.5)


def _window(planner: dwa.DwaPlanner) -> list[tuple[float, float]]:
    pairs: list[tuple[float, float]] = []
    for v0, w0 in itertools.product((0.0, 0.8, 1.6, 2.0), (-4.0, -1.0, 0.0, 2.5, 4.0)):
        vs, ws = planner.window(v0, w0)
        pairs.extend(zip(vs.tolist(), ws.tolist(), strict=True))
    return pairs


def _changed_by_the_limiter(limits: CommandLimits, pairs: list[tuple[float, float]]) -> int:
    v = np.array([p[0] for p in pairs])
    w = np.array([p[1] for p in pairs])
    tv, tw = limits.target(v, w, ARRAY)
    return int(np.sum((np.abs(tv - v) > 1e-9) | (np.abs(tw - w) > 1e-9)))


def test_the_skid_bases_dynamic_window_holds_only_commands_its_wheels_follow() -> None:
    scenario = _scene("jackal")
    planner: Any = make_planner("dwa", scenario)
    pairs = _window(planner)
    assert len(pairs) > 500
    assert _changed_by_the_limiter(CommandLimits(scenario.robot), pairs) == 0


def test_the_window_check_finds_limits_taken_from_the_geometric_track() -> None:
    # The Jackal's wheels are commanded as if 1.5 track apart; a window built with the
    # geometric half track holds turns the limiter then slows: the check says no.
    scenario = _scene("jackal")
    planner: Any = make_planner("dwa", scenario)
    geometric = dataclasses.replace(planner.motion, half_track=0.5 * scenario.robot.track)
    wrong = dwa.DwaPlanner(geometric, scenario.controller, planner.params)
    assert _changed_by_the_limiter(CommandLimits(scenario.robot), _window(wrong)) > 0
