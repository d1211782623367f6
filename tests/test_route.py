"""The route over the known map (iapf.planners.route.plan) and its followers."""

from __future__ import annotations

import dataclasses
import itertools
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from iapf.analysis.barn_score import barn_score
from iapf.planners.route.follow import half_width
from iapf.planners.route.plan import (
    Discs,
    Route,
    RouteParams,
    clearance_map,
    corner_speeds,
    grid_path,
    plan_route,
    shortcut,
    surface_clearance,
)
from iapf.sim.loop import Reason, simulate
from iapf.sim.plant import KinematicPlant
from iapf.sim.registry import make_plant
from iapf.world.assets import barn_sample_dir
from iapf.world.barn import barn_scenario, load_path_cells, optimal_path_length, path_file
from iapf.world.scenario import Scenario, scenario_from_mapping

PARAMS = RouteParams()


def _wall(gap: float, y: float = 0.0, reach: float = 3.0) -> np.ndarray:
    """Touching discs of radius 0.075 along y = ``y`` from -``reach`` to ``reach`` [m],
    leaving a gap of ``gap`` [m] between disc surfaces centred on x = 0."""
    offsets = 0.5 * gap + 0.075 + 0.15 * np.arange(int((reach - 0.5 * gap) / 0.15) + 1)
    xs = np.concatenate([-offsets[::-1], offsets])
    return np.column_stack((xs, np.full(len(xs), y)))


def _along(points: np.ndarray, step: float = 0.01) -> np.ndarray:
    """Points every ``step`` [m] along a polyline."""
    out = [points[:1]]
    for a, b in itertools.pairwise(points):
        n = max(2, math.ceil(float(np.hypot(*(b - a))) / step) + 1)
        t = np.linspace(0.0, 1.0, n)[1:, None]
        out.append(a * (1.0 - t) + b * t)
    return np.vstack(out)


def _route_clearance(route_points: np.ndarray, centres: np.ndarray, radius: float) -> float:
    return float(
        surface_clearance(_along(route_points), centres, np.full(len(centres), radius)).min()
    )


def test_route_takes_a_gap_wider_than_the_robot_and_keeps_its_width_clear() -> None:
    centres = _wall(0.6)  # a 0.6 m gap, robot 0.4 m wide
    route = plan_route(
        (0.0, -2.0), (0.0, 2.0), centres, np.full(len(centres), 0.075), 0.2, 1.0, PARAMS
    )
    assert route.found
    assert route.length < 4.2  # straight through the gap, not round the wall's ends
    assert _route_clearance(route.points, centres, 0.075) >= 0.2


def test_inflation_closes_a_gap_narrower_than_the_robot() -> None:
    """The same check says no to the route planned without inflation: that one goes
    through a 0.3 m gap a 0.4 m robot cannot pass."""
    centres = _wall(0.3)
    radii = np.full(len(centres), 0.075)
    inflated = plan_route((0.0, -2.0), (0.0, 2.0), centres, radii, 0.2, 1.0, PARAMS)
    assert inflated.found
    assert inflated.length > 6.0  # round an end of the 6 m wall
    assert _route_clearance(inflated.points, centres, 0.075) >= 0.2
    bare = plan_route((0.0, -2.0), (0.0, 2.0), centres, radii, 0.0, 1.0, RouteParams(margin=0.0))
    assert bare.length < 4.2
    assert _route_clearance(bare.points, centres, 0.075) < 0.2


def test_a_closed_map_gives_the_straight_segment_not_found() -> None:
    ring = np.array([(math.cos(a), math.sin(a)) for a in np.linspace(0, 2 * math.pi, 60)])
    route = plan_route((0.0, 0.0), (5.0, 0.0), ring, np.full(60, 0.1), 0.2, 1.0, PARAMS)
    assert not route.found
    assert len(route.points) == 2


@settings(max_examples=25, deadline=None)
@given(
    seed=st.integers(0, 10_000),
    count=st.integers(5, 40),
    half=st.floats(0.1, 0.3),
)
def test_every_found_route_keeps_the_half_width_clear(seed: int, count: int, half: float) -> None:
    """Random disc fields: wherever a route is found, no point of it comes within the
    robot's half-width of a disc (start and goal are kept clear of the discs)."""
    rng = np.random.default_rng(seed)
    centres = rng.uniform(-3.0, 3.0, (count, 2))
    radii = rng.uniform(0.05, 0.4, count)
    start, goal = (-4.0, -4.0), (4.0, 4.0)
    route = plan_route(start, goal, centres, radii, half, 1.0, PARAMS)
    assert route.points[0].tolist() == list(start)
    assert route.points[-1].tolist() == list(goal)
    if route.found:
        along = _along(route.points)
        assert float(surface_clearance(along, centres, radii).min()) >= half


def test_corner_speed_falls_with_the_turn_and_the_goal_is_a_stop() -> None:
    pts = np.array([(0.0, 0.0), (1.0, 0.0), (2.0, 0.2), (2.0, 1.2), (1.0, 1.2)])
    speed = corner_speeds(pts, 2.0, 0.25)
    assert speed[0] == 2.0
    assert speed[1] > speed[2] >= 0.5  # 11 deg, then 79 deg
    assert speed[3] == pytest.approx(0.5)  # 90 deg: the floor
    assert speed[-1] == 0.0


@settings(max_examples=30, deadline=None)
@given(s=st.floats(0.0, 6.0), a=st.floats(0.5, 4.0))
def test_the_speed_profile_lets_the_robot_brake_to_every_corner(s: float, a: float) -> None:
    centres = _wall(0.6)
    route = plan_route(
        (0.0, -2.0), (0.0, 2.0), centres, np.full(len(centres), 0.075), 0.2, 2.0, PARAMS
    )
    v = route.speed_at(s, 2.0, a)
    for sk, vk in zip(route.s, route.speed, strict=True):
        if sk > s:
            assert v * v <= vk * vk + 2.0 * a * (sk - s) + 1e-9


def _gap_scene(gap: float, name: str) -> Scenario:
    wall = _wall(gap, y=2.0)
    return scenario_from_mapping(
        {
            "name": name,
            "start": {"x": -1.0, "y": 0.0, "theta": 1.57},
            "goal": {"x": 1.0, "y": 4.0},
            "obstacles": [{"centre": [float(x), float(y)], "radius": 0.075} for x, y in wall],
            "allow_overlap": True,
            "controller": {"v_max": 1.0},
            "simulation": {"time_limit": 40.0},
        }
    )


@pytest.mark.parametrize("planner", ["route-iapf", "route-dwa"])
def test_follower_reaches_the_goal_through_a_narrow_gap(planner: str) -> None:
    """A 0.5 m gap in a 6 m wall, the diffbot 0.4 m wide, the start and the goal off
    the gap's axis: the follower goes through the gap (not round the wall) without contact."""
    scene = _gap_scene(0.5, "gap-0.5")
    result = simulate(scene, planner, KinematicPlant())
    assert result.reason is Reason.REACHED, result.message
    crossing = np.flatnonzero(np.diff(np.sign(result.trajectory.y - 2.0)))
    assert len(crossing) == 1
    assert abs(float(result.trajectory.x[crossing[0]])) < 0.25


@pytest.mark.parametrize("planner", ["route-iapf", "route-dwa"])
def test_follower_goes_round_a_gap_the_robot_cannot_pass(planner: str) -> None:
    scene = _gap_scene(0.3, "gap-0.3")
    result = simulate(scene, planner, KinematicPlant())
    assert result.reason is Reason.REACHED, result.message
    crossing = np.flatnonzero(np.diff(np.sign(result.trajectory.y - 2.0)))
    assert abs(float(result.trajectory.x[crossing[0]])) > 3.0


def _jackal_gap_scene(gap: float) -> Scenario:
    wall = _wall(gap, y=2.0)
    return scenario_from_mapping(
        {
            "name": f"jackal-gap-{gap:g}",
            "start": {"x": 0.0, "y": 0.0, "theta": 1.57},
            "goal": {"x": 0.0, "y": 4.5},
            "obstacles": [{"centre": [float(x), float(y)], "radius": 0.075} for x, y in wall],
            "allow_overlap": True,
            "robot": "jackal",
            "controller": {"v_max": 2.0, "omega_max": 4.0},
            "simulation": {"time_limit": 30.0},
        }
    )


def test_the_route_sizes_a_box_robot_by_its_width_not_its_bounding_circle() -> None:
    """A 0.55 m gap: wider than the Jackal's 0.43 m box, narrower than its 0.666 m
    bounding circle. The route goes through it; grown by the circle it could not."""
    scene = _jackal_gap_scene(0.55)
    centres = np.array([o.centre for o in scene.obstacles])
    radii = np.array([o.radius for o in scene.obstacles])
    fp = scene.robot.footprint
    ends = ((0.0, 0.0), (0.0, 4.5))
    by_width = plan_route(*ends, centres, radii, half_width(scene.robot), 2.0, PARAMS)
    assert by_width.length < 4.7
    by_circle = plan_route(*ends, centres, radii, fp.radius, 2.0, PARAMS)
    assert by_circle.length > 6.0


@pytest.mark.parametrize("planner", ["route-iapf", "route-dwa"])
def test_box_robot_follows_the_route_through_a_gap_its_circle_would_not_pass(planner: str) -> None:
    """The kinematic plant judges contact against the Jackal's box: no contact, through
    the gap."""
    result = simulate(_jackal_gap_scene(0.55), planner, KinematicPlant())
    assert result.reason is Reason.REACHED, result.message
    crossing = np.flatnonzero(np.diff(np.sign(result.trajectory.y - 2.0)))
    assert abs(float(result.trajectory.x[crossing[0]])) < 0.2


@pytest.mark.parametrize("world", [0, 2, 250])
def test_route_iapf_crosses_the_carried_barn_worlds_on_the_ideal_plant(world: int) -> None:
    """The three BARN worlds the project carries, the Jackal, the challenge's task:
    reached without contact, at a mean speed along the optimal path of at least
    0.5 m/s (score >= 0.25; a score of 0.5 is t <= 2T, 1 m/s)."""
    folder = barn_sample_dir()
    scene = barn_scenario(folder, world, "jackal")
    length = optimal_path_length(load_path_cells(path_file(folder, world)))
    result = simulate(scene, "route-iapf", KinematicPlant())
    assert result.reason is Reason.REACHED, result.message
    assert barn_score(True, float(result.trajectory.t[-1]), length) >= 0.25


@pytest.mark.slow
@pytest.mark.mujoco
@pytest.mark.parametrize("world", [0, 2])
def test_route_iapf_crosses_carried_barn_worlds_on_mujoco(world: int) -> None:
    """The same on MuJoCo's skid-steer Jackal, which turns slower than commanded:
    reached without contact within the challenge's 100 s."""
    pytest.importorskip("mujoco")
    scene = barn_scenario(barn_sample_dir(), world, "jackal")
    plant = make_plant("mujoco")
    try:
        result = simulate(scene, "route-iapf", plant)
    finally:
        plant.close()
    assert result.reason is Reason.REACHED, result.message


def _zigzag() -> Route:
    pts = np.array([(0.0, -2.0), (0.5, -0.5), (-0.5, 0.5), (0.0, 2.0)])
    s = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(pts, axis=0).T))])
    return Route(pts, s, corner_speeds(pts, 1.0, 0.25), True)


_ZIGZAG = _zigzag()


@settings(max_examples=40, deadline=None)
@given(
    x=st.floats(-3.0, 3.0),
    y=st.floats(-3.0, 3.0),
    low=st.floats(0.0, 5.0),
    span=st.floats(0.0, 3.0),
)
def test_progress_stays_in_its_window_and_is_the_nearest_point_there(
    x: float, y: float, low: float, span: float
) -> None:
    """Route.project returns an arc length in [low, high], and no point of the route in
    that window is nearer (x, y) than the point it returns."""
    route = _ZIGZAG
    high = min(low + span, route.length)
    low = min(low, high)
    got = route.project(x, y, low, high)
    assert low - 1e-9 <= got <= high + 1e-9
    px, py = route.at(got)
    best = math.hypot(px - x, py - y)
    for t in np.linspace(low, high, 200):
        qx, qy = route.at(float(t))
        assert best <= math.hypot(qx - x, qy - y) + 1e-6


def _open_jackal() -> Scenario:
    """The Jackal on an open field (its route is planned in no time)."""
    return scenario_from_mapping(
        {
            "name": "open",
            "robot": "jackal",
            "start": {"x": -2.0, "y": 8.0, "theta": 0.0},
            "goal": {"x": 8.0, "y": 8.0},
        }
    )


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 10_000))
def test_route_iapf_field_sums_exactly_the_obstacles_within_influence(seed: int) -> None:
    """The field picks its pushing obstacles with NumPy first; its force must be the sum,
    in scenario order, over every obstacle within ``influence`` (bit for bit), obstacles
    just inside and just outside the reach included."""
    from iapf.core.planning import ObstacleView
    from iapf.sim.registry import make_planner

    rng = np.random.default_rng(seed)
    planner = make_planner("route-iapf", _open_jackal())
    x, y = rng.uniform(-4.0, 0.0), rng.uniform(3.0, 13.0)
    w, p = planner.tracker.half_width, planner.params
    angles = rng.uniform(0.0, 2.0 * math.pi, 40)
    radii = rng.uniform(0.05, 0.1, 40)
    reach = w + p.influence + rng.choice([-1e-12, 1e-12, -0.05, 0.05, 0.2], 40)
    centres = tuple(
        (x + (d + r) * math.cos(a), y + (d + r) * math.sin(a))
        for d, r, a in zip(reach, radii, angles, strict=True)
    )
    view = ObstacleView(centres, tuple(radii.tolist()), ((0.0, 0.0),) * 40)
    aim = (x + 1.0, y + 2.0)
    got = planner.field(x, y, aim, view)
    dist = math.hypot(aim[0] - x, aim[1] - y)
    fx, fy = (aim[0] - x) / dist, (aim[1] - y) / dist
    for (cx, cy), r in zip(centres, radii.tolist(), strict=True):
        centre = math.hypot(x - cx, y - cy)
        d = centre - r - w
        if d >= p.influence:
            continue
        push = p.repulsion * min(p.influence / max(d, 1e-6) - 1.0, p.push_cap)
        fx += push * (x - cx) / centre
        fy += push * (y - cy) / centre
    assert got == (fx, fy)


@settings(max_examples=25, deadline=None)
@given(
    count=st.integers(0, 300),
    sizes=st.lists(st.floats(0.01, 1.0), min_size=1, max_size=10),
    seed=st.integers(0, 1000),
)
def test_surface_clearance_is_the_nearest_surface_of_any_disc(
    count: int, sizes: list[float], seed: int
) -> None:
    """The k-d tree search (many discs of few sizes) gives what the brute force gives."""
    rng = np.random.default_rng(seed)
    centres = rng.uniform(-5, 5, (count, 2))
    radii = rng.choice(np.asarray(sizes), count) if count else np.zeros(0)
    points = rng.uniform(-6, 6, (500, 2))
    brute = np.full(len(points), np.inf)
    for (cx, cy), r in zip(centres, radii, strict=True):
        brute = np.minimum(brute, np.hypot(points[:, 0] - cx, points[:, 1] - cy) - r)
    assert np.array_equal(surface_clearance(points, centres, radii), brute)


@settings(max_examples=25, deadline=None)
@given(count=st.integers(0, 300), cap=st.floats(0.0, 2.0), seed=st.integers(0, 1000))
def test_a_capped_clearance_is_exact_up_to_the_cap(count: int, cap: float, seed: int) -> None:
    """Below the cap a capped search gives the exact clearance; past it, the exact one
    or inf, never a value that understates it."""
    rng = np.random.default_rng(seed)
    centres = rng.uniform(-5, 5, (count, 2))
    radii = np.full(count, 0.075)
    points = rng.uniform(-6, 6, (500, 2))
    discs = Discs(centres, radii)
    exact, capped = discs.clearance(points), discs.clearance(points, cap)
    near = exact <= cap
    assert np.array_equal(capped[near], exact[near])
    assert np.all((capped[~near] == exact[~near]) | np.isinf(capped[~near]))


def _shortcut_one_by_one(points: np.ndarray, discs: Discs, floor: float, step: float) -> np.ndarray:
    """Step 4 checked one segment at a time: each vertex joined to the farthest later one
    whose every segment on the way keeps the clearance the polyline had."""
    own = discs.clearance(points)
    kept, i = [0], 0
    while i < len(points) - 1:
        j = i + 1
        need = min(floor, float(own[i]), float(own[j]))
        while j + 1 < len(points):
            need_next = min(need, float(own[j + 1]))
            a, b = points[i], points[j + 1]
            n = max(2, math.ceil(float(np.hypot(*(b - a))) / step) + 1)
            t = np.linspace(0.0, 1.0, n)[:, None]
            if discs.clearance(a * (1.0 - t) + b * t).min() < need_next:
                break
            j, need = j + 1, need_next
        kept.append(j)
        i = j
    return points[kept]


@settings(max_examples=30, deadline=None)
@given(count=st.integers(1, 250), seed=st.integers(0, 1000))
def test_the_batched_shortcut_and_the_capped_map_change_no_route(count: int, seed: int) -> None:
    """The grid path over a map capped at inflation + comfort is the one over the exact
    map, and shortcutting it in batches keeps the vertices one-by-one keeps."""
    rng = np.random.default_rng(seed)
    centres = rng.uniform(-3, 3, (count, 2))
    radii = np.full(count, 0.075)
    start, goal = (-4.0, -4.0), (4.0, 4.0)
    inflation = 0.25 + PARAMS.margin
    cap = inflation + PARAMS.comfort
    discs = Discs(centres, radii)
    ends = np.array([start, goal])
    exact = clearance_map(discs, ends, PARAMS)
    capped = clearance_map(discs, ends, PARAMS, cap)
    if count >= 64:  # searched through a tree: the cap cuts the search far from the discs
        assert np.isinf(capped.clearance).any()
    cells = grid_path(exact, start, goal, inflation, PARAMS)
    assert grid_path(capped, start, goal, inflation, PARAMS) == cells
    if cells is None:
        return
    points = np.vstack([ends[:1], np.array([exact.centre(i, j) for i, j in cells]), ends[1:]])
    step = 0.5 * PARAMS.resolution
    batched = shortcut(points, discs, cap, step)
    assert np.array_equal(batched, _shortcut_one_by_one(points, discs, cap, step))


@settings(max_examples=60, deadline=None)
@given(
    x=st.floats(-3.0, 3.0),
    y=st.floats(-3.0, 3.0),
    r=st.floats(0.01, 0.5),
    low=st.floats(0.0, 5.0),
)
def test_a_disc_affects_the_route_ahead_only_within_its_reach(
    x: float, y: float, r: float, low: float
) -> None:
    """Route.affected_by against the route's points past ``low``, sampled every mm: a
    disc affects it when its surface comes within the reach of one of them, and a disc
    beside the part already driven does not."""
    route = dataclasses.replace(_ZIGZAG, reach=0.3)
    low = min(low, route.length)
    ahead = np.array([route.at(float(t)) for t in np.arange(low, route.length + 1e-3, 1e-3)])
    gap = float(np.min(np.hypot(ahead[:, 0] - x, ahead[:, 1] - y))) - r
    if abs(gap - 0.3) > 2e-3:  # clear of the sampling's own error
        assert route.affected_by(np.array([[x, y]]), np.array([r]), low) == (gap < 0.3)
