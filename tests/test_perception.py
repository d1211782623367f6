"""Perception under sensing: lidar: circles from scans, nothing behind walls, tracks."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from iapf.core.control import Command
from iapf.sim.laser_sight import LaserSight, MapParams, ScanMap
from iapf.sim.loop import simulate
from iapf.sim.perception import PerceptionParams, Tracker, _first_of, _greedy, circles
from iapf.sim.plant import KinematicPlant
from iapf.world.lidar import Scan
from iapf.world.scenario import Scenario, load_scenario, scenario_from_mapping

ROOT = Path(__file__).resolve().parents[1]


def _scene(obstacles: list[dict[str, Any]], **extra: Any) -> Scenario:
    data = {
        "name": "seen",
        "start": {"x": 0.0, "y": 0.0, "theta": 0.0},
        "goal": {"x": 9.0, "y": 5.0},
        "obstacles": obstacles,
        "sensing": "lidar",
        **extra,
    }
    return scenario_from_mapping(data, "seen")


def _nearest(view_centres: tuple[tuple[float, float], ...], x: float, y: float) -> float:
    return min((math.hypot(cx - x, cy - y) for cx, cy in view_centres), default=math.inf)


def test_a_large_circle_is_fitted_and_a_small_one_covered() -> None:
    scenario = _scene(
        [{"centre": [3.0, 0.0], "radius": 0.5}, {"centre": [2.0, 2.0], "radius": 0.075}]
    )
    plant = KinematicPlant()
    plant.reset(scenario)
    centres, radii = circles(plant.scan(), PerceptionParams())
    big = [r for (x, y), r in zip(centres.tolist(), radii.tolist(), strict=True) if x > 2.6]
    assert len(big) == 1
    assert big[0] == pytest.approx(0.5, abs=0.06)
    near_small = [(x, y) for x, y in centres.tolist() if math.hypot(x - 2.0, y - 2.0) < 0.2]
    assert near_small


def test_nothing_behind_a_wall_or_beyond_the_range_is_shown() -> None:
    scenario = _scene(
        [
            {"centre": [3.0, 0.0], "radius": 1.0},  # the wall
            {"centre": [5.5, 0.0], "radius": 0.3},  # hidden behind it
            {"centre": [0.0, 4.0], "radius": 0.3},  # in plain view
            {"centre": [-10.0, -8.0], "radius": 0.3},  # beyond 10 m
        ],
        allow_overlap=True,
    )
    plant = KinematicPlant()
    plant.reset(scenario)
    sight = LaserSight(scenario, "dwa")
    sight.attach(plant)
    view = sight.view(0.0)
    assert _nearest(view.centres, 0.0, 4.0) < 0.35  # what the laser sees is shown
    assert _nearest(view.centres, 5.5, 0.0) > 1.0  # what it cannot see is not
    assert _nearest(view.centres, -10.0, -8.0) > 1.0


def _track(velocity: tuple[float, float], seconds: float = 1.5) -> tuple[float, float]:
    scenario = _scene([{"centre": [3.0, 1.0], "radius": 0.3, "velocity": list(velocity)}])
    plant = KinematicPlant()
    plant.reset(scenario)
    tracker = Tracker(scenario.lidar, PerceptionParams())
    view = tracker.update(plant.scan())
    steps = round(scenario.lidar.period / scenario.simulation.dt)
    while plant.state.t < seconds:
        for _ in range(steps):
            plant.step(Command(0.0, 0.0), scenario.simulation.dt)
        view = tracker.update(plant.scan())
    x, y = 3.0 + velocity[0] * plant.state.t, 1.0 + velocity[1] * plant.state.t
    k = min(
        range(view.size), key=lambda i: math.hypot(view.centres[i][0] - x, view.centres[i][1] - y)
    )
    return view.velocities[k]


def test_a_moving_obstacle_is_tracked_and_a_static_one_is_not_moving() -> None:
    vx, vy = _track((0.4, -0.2))
    assert vx == pytest.approx(0.4, abs=0.1)
    assert vy == pytest.approx(-0.2, abs=0.1)
    assert _track((0.0, 0.0)) == (0.0, 0.0)


def test_truth_sensing_is_the_default_and_lidar_runs_from_the_scan() -> None:
    en3 = load_scenario(ROOT / "scenarios" / "en3.yaml")
    assert en3.sensing == "truth"
    truth = simulate(en3, "iapf-robust", KinematicPlant())
    assert "lidar_scans" not in truth.extras
    lidar = simulate(en3.model_copy(update={"sensing": "lidar"}), "iapf-robust", KinematicPlant())
    # One scan per laser period (40 Hz), not one per control step (100 Hz).
    expected = lidar.trajectory.t[-1] / en3.lidar.period
    assert lidar.extras["lidar_scans"] == pytest.approx(expected, rel=0.05)
    assert lidar.success
    assert (truth.record.sensing, lidar.record.sensing) == ("truth", "lidar")


def test_an_obstacle_at_the_border_of_the_view_keeps_its_circle() -> None:
    """Seen whole, then turned away until it lies at the edge of the 270 degree view: the
    cut arc neither moves the obstacle's centre nor splits it into pieces (the paper's
    IAPF, which sees centres only, got stuck on those in EN1 and EN4-EN6)."""
    from iapf.core.raycast import first_hits
    from iapf.world.lidar import LidarModel

    scenario = _scene([{"centre": [5.0, 5.0], "radius": 0.5}])
    plant = KinematicPlant()
    plant.reset(scenario.model_copy(update={"start": scenario.start.model_copy(update={"y": 5.0})}))
    whole = plant.scan()
    tracker = Tracker(scenario.lidar, PerceptionParams())
    tracker.update(whole)
    laser = LidarModel(scenario.lidar, scenario.robot)  # its range noise
    x, y, _ = whole.origin
    seen = []
    for k, yaw in enumerate((1.8, 2.0, 2.2, 2.3, 2.35)):  # the circle drifts to the border
        turned = plant.scan()
        # The same laser turned in place: rays from the same point at the new heading.
        ranges = first_hits(
            (x, y), turned.angles + yaw, np.array([[5.0, 5.0]]), np.array([0.5]), 10.0
        )
        seen.append(tracker.update(laser.finish(ranges, 0.1 * (k + 1), (x, y, yaw))))
    for view in seen:
        assert view.size == 1, view
        assert _nearest(view.centres, 5.0, 5.0) < 0.05
        assert view.radii[0] == pytest.approx(0.5, abs=0.06)


def _route_follower_sighted(scenario: Scenario) -> tuple[KinematicPlant, LaserSight]:
    """A kinematic plant at the start of ``scenario`` and route-iapf's sight, scanned once."""
    plant = KinematicPlant()
    plant.reset(scenario)
    sight = LaserSight(scenario, "route-iapf")
    sight.attach(plant)
    sight.view(0.0)
    return plant, sight


def test_a_map_planner_planned_again_starts_from_where_the_robot_is() -> None:
    """Rebuilt on the grown map, the route runs from the robot to the goal and its moving
    goal lies ahead of the robot (a route from the scenario's start put it behind: the
    follower turned back after every rebuild)."""
    # On the straight route, first in the laser's 10 m range after about 3 m.
    scenario = _scene(
        [{"centre": [13.0, 0.0], "radius": 0.3}], robot="jackal", goal={"x": 16.0, "y": 0.0}
    )
    plant, sight = _route_follower_sighted(scenario)
    dt = scenario.simulation.dt
    first = sight.planner
    while sight.planner is first:  # straight along x
        plant.step(Command(0.5, 0.0), dt)
        sight.view(plant.state.t)  # the planner is rebuilt here, at this pose
        assert plant.state.t < 10.0
    x, y = plant.state.x, plant.state.y
    assert x > 2.5
    route = sight.planner.tracker.route  # type: ignore[attr-defined]
    assert route.points[0] == pytest.approx((x, y), abs=1e-9)
    aim = sight.planner.tracker.advance(x, y)  # type: ignore[attr-defined]
    to_goal = (scenario.goal.x - x, scenario.goal.y - y)
    assert (aim[0] - x) * to_goal[0] + (aim[1] - y) * to_goal[1] > 0.0


def _plans_standing(aside: float) -> float:
    """Plans made by a route follower standing still 2 s, an obstacle ``aside`` [m] off
    its straight route."""
    scenario = _scene([{"centre": [4.0, 4.0 / 9.0 * 5.0 + aside], "radius": 0.3}], robot="jackal")
    plant, sight = _route_follower_sighted(scenario)
    dt = scenario.simulation.dt
    while plant.state.t < 2.0:
        plant.step(Command(0.0, 0.0), dt)
        sight.view(plant.state.t)
    return sight.extras()["lidar_plans"]


def test_a_route_is_planned_again_when_the_map_comes_near_it_and_only_then() -> None:
    """An obstacle 2 m beside the straight route never makes it planned again (the
    first plan, at the start, is the only one); one on it does, at most once a second
    while its cells near the route keep coming in."""
    assert _plans_standing(2.0) == 1
    assert 2 <= _plans_standing(0.0) <= 3


def test_a_wall_of_touching_cylinders_is_not_fitted_as_a_circle_over_free_ground() -> None:
    """Touching 0.075 m cylinders along a gentle arc (a BARN wall) fit a circle of about
    a metre whose disc reaches out beside the wall, over ground the laser sees empty:
    that circle is not shown (the wall is covered by pieces), and a lone 0.5 m
    cylinder is still fitted."""
    from iapf.sim.perception import detections

    centre, bend = np.array([4.0, 0.0]), 1.5
    angles = np.pi + np.linspace(-0.35, 0.35, 12)  # the arc facing the robot at the origin
    wall = [
        {"centre": (centre + bend * np.array([np.cos(a), np.sin(a)])).tolist(), "radius": 0.075}
        for a in angles
    ]
    plant = KinematicPlant()
    plant.reset(_scene(wall, goal={"x": -3.0, "y": 5.0}, allow_overlap=True))
    _, radii, trusted = detections(plant.scan(), PerceptionParams())
    assert len(radii)
    assert not trusted.any()
    assert radii.max() < 0.2
    # The wall's returns do make a trusted fit (radius, residual, convex side): it is
    # the ground seen through its disc that refuses it.
    from iapf.sim.perception import _clustered, _fits, _seen_through, _trusted

    scan = plant.scan()
    pts, starts, ends = _clustered(scan, PerceptionParams().gap)
    k = int(np.argmax(ends - starts))
    fit_centre, size, good = _fits(pts, starts[k : k + 1], ends[k : k + 1])
    sensor = np.asarray(scan.origin[:2])
    assert good[0]
    assert _trusted(fit_centre[0], size[0], pts[starts[k] : ends[k]], sensor, PerceptionParams())
    assert _seen_through(fit_centre[0], float(size[0, 0]), scan, PerceptionParams().gap)
    lone = KinematicPlant()
    lone.reset(_scene([{"centre": [3.0, 0.0], "radius": 0.5}]))
    _, radii, trusted = detections(lone.scan(), PerceptionParams())
    assert trusted.sum() == 1


@settings(max_examples=200, deadline=None)
@given(st.lists(st.integers(0, 9), max_size=40))
def test_first_of_flags_each_value_s_first_entry(ends: list[int]) -> None:
    flags = _first_of(np.asarray(ends, dtype=np.intp), 10)
    assert flags.tolist() == [ends.index(e) == k for k, e in enumerate(ends)]


def _scan_at(points: list[tuple[float, float]]) -> Scan:
    """A scan from the origin whose returns fall on ``points`` (one beam each)."""
    xy = np.asarray(points, dtype=float).reshape(-1, 2)
    return Scan(np.arctan2(xy[:, 1], xy[:, 0]), np.hypot(xy[:, 0], xy[:, 1]), 0.0, (0, 0, 0))


def test_a_cell_is_occupied_once_at_its_second_return_and_in_key_order() -> None:
    grid = ScanMap(MapParams(cell=1.0, hits=2))
    assert grid.add(_scan_at([(2.5, 0.5), (0.5, 3.5), (-1.5, 2.5)])) == []
    # The second return in (2, 0) and in (-2, 2) occupies them; (5, 5) has one.
    new = grid.add(_scan_at([(2.4, 0.6), (5.5, 5.5), (-1.6, 2.4)]))
    assert new == [(-2, 2), (2, 0)]
    assert grid.add(_scan_at([(2.5, 0.5), (5.5, 5.6)])) == [(5, 5)]
    assert grid.occupied == {(-2, 2), (2, 0), (5, 5)}
    assert grid.add(_scan_at([(0.5, 3.5), (0.6, 3.4)])) == [(0, 3)]
    assert grid.add(_scan_at([])) == []


@settings(max_examples=100, deadline=None)
@given(
    st.lists(
        st.tuples(st.floats(-50.0, 50.0), st.floats(-50.0, 50.0)).filter(
            lambda q: math.hypot(*q) > 1e-3
        ),
        min_size=1,
        max_size=30,
    )
)
def test_every_return_occupies_the_cell_that_holds_it(points: list[tuple[float, float]]) -> None:
    """In every quadrant: a cell is (floor(x / cell), floor(y / cell)) of its returns."""
    grid = ScanMap(MapParams(cell=0.05, hits=1))
    scan = _scan_at(points)
    new = grid.add(scan)
    expected = {(math.floor(x / 0.05), math.floor(y / 0.05)) for x, y in scan.points().tolist()}
    assert grid.occupied == expected
    assert sorted(new) == sorted(expected)


def test_a_scan_s_points_are_computed_once_and_cannot_be_changed() -> None:
    scan = _scan_at([(1.0, 2.0), (3.0, -1.0)])
    pts = scan.points()
    assert scan.points() is pts
    assert pts.ravel().tolist() == pytest.approx([1.0, 2.0, 3.0, -1.0])
    with pytest.raises(ValueError, match="read-only"):
        pts[0, 0] = 5.0


@settings(max_examples=200, deadline=None)
@given(
    st.dictionaries(
        st.tuples(st.integers(0, 6), st.integers(0, 6)),
        st.sampled_from([0.0, 0.05, 0.1, 0.1, 0.2, 0.3]),  # ties on purpose
        max_size=30,
    )
)
def test_matching_takes_the_closest_free_pairs_first(pairs: dict[tuple[int, int], float]) -> None:
    ii = np.asarray([i for i, _ in pairs], dtype=np.intp)
    jj = np.asarray([j for _, j in pairs], dtype=np.intp)
    dd = np.asarray(list(pairs.values()), dtype=float)
    tracks, dets = np.zeros(7, dtype=bool), np.zeros(7, dtype=bool)
    rows, cols = _greedy(ii, jj, dd, tracks, dets)
    # One pair at a time, closest first (ties in track, then detection order).
    taken: set[tuple[int, int]] = set()
    for (i, j), _ in sorted(pairs.items(), key=lambda kv: (kv[1], kv[0])):
        if all(i != a and j != b for a, b in taken):
            taken.add((i, j))
    assert set(zip(rows.tolist(), cols.tolist(), strict=True)) == taken
    assert len(rows) == len(taken)
    assert tracks.tolist() == [any(i == a for a, _ in taken) for i in range(7)]
    assert dets.tolist() == [any(j == b for _, b in taken) for j in range(7)]
