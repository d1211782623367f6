"""The footprint geometry: the signed gap from an oriented box to discs, and its users."""

from __future__ import annotations

import dataclasses
import math
from types import SimpleNamespace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from iapf.core.control import Command
from iapf.core.errors import InputFileError
from iapf.core.footprint import Footprint, box_disc_gap
from iapf.core.planning import ObstacleView, Pose
from iapf.core.shield import Shield, rollout_one
from iapf.planners import dwa
from iapf.sim.metrics import compute_metrics
from iapf.sim.plant import KinematicPlant
from iapf.sim.registry import make_planner
from iapf.world.robot import load_robot_spec
from iapf.world.scenario import Scenario, scenario_from_mapping

JACKAL = load_robot_spec("jackal")
BOX = JACKAL.footprint  # 0.508 x 0.430 m, bounding radius 0.3328 m

coords = st.floats(-3.0, 3.0, allow_nan=False)
angles = st.floats(-math.pi, math.pi, allow_nan=False)
halves = st.floats(0.05, 0.6, allow_nan=False)
radii = st.floats(0.0, 0.5, allow_nan=False)


def _boundary_distance(hl: float, hw: float, px: float, py: float) -> float:
    """Distance from a point (box frame) to the box's edge, by dense sampling (brute force)."""
    s = np.linspace(-1.0, 1.0, 4001)
    edge = np.concatenate(
        [
            np.stack([s * hl, np.full_like(s, hw)], 1),
            np.stack([s * hl, np.full_like(s, -hw)], 1),
            np.stack([np.full_like(s, hl), s * hw], 1),
            np.stack([np.full_like(s, -hl), s * hw], 1),
        ]
    )
    return float(np.min(np.hypot(edge[:, 0] - px, edge[:, 1] - py)))


@settings(max_examples=200, deadline=None)
@given(coords, coords, angles, halves, halves, coords, coords, radii)
def test_the_gap_is_the_distance_to_the_edge_less_the_radius(
    x: float, y: float, th: float, hl: float, hw: float, cx: float, cy: float, r: float
) -> None:
    gap = float(box_disc_gap(x, y, th, hl, hw, [(cx, cy)], [r])[0])
    # The disc centre in the box frame, then the brute-force distance to the edge.
    dx, dy = cx - x, cy - y
    px = math.cos(th) * dx + math.sin(th) * dy
    py = -math.sin(th) * dx + math.cos(th) * dy
    inside = abs(px) <= hl and abs(py) <= hw
    edge = _boundary_distance(hl, hw, px, py)
    expected = (-edge if inside else edge) - r
    assert gap == pytest.approx(expected, abs=2e-3 * max(hl, hw) + 1e-9)


@settings(max_examples=200, deadline=None)
@given(coords, coords, angles, halves, halves, coords, coords, radii)
def test_the_box_lies_between_its_inscribed_and_bounding_circles(
    x: float, y: float, th: float, hl: float, hw: float, cx: float, cy: float, r: float
) -> None:
    box = Footprint(math.hypot(hl, hw), hl, hw)
    gap = float(box.gaps(x, y, th, [(cx, cy)], [r])[0])
    dist = math.hypot(cx - x, cy - y)
    assert dist - r - box.radius - 1e-9 <= gap <= dist - r - box.inscribed + 1e-9


@settings(max_examples=100, deadline=None)
@given(coords, coords, angles, angles, halves, halves, coords, coords, radii)
def test_the_gap_does_not_depend_on_the_frame(
    x: float, y: float, th: float, phi: float, hl: float, hw: float, cx: float, cy: float, r: float
) -> None:
    """Rotating and shifting the whole scene, or turning the box by π, changes nothing."""
    c, s = math.cos(phi), math.sin(phi)
    gap = box_disc_gap(x, y, th, hl, hw, [(cx, cy)], [r])[0]
    turned = box_disc_gap(
        c * x - s * y + 1.0,
        s * x + c * y - 2.0,
        th + phi,
        hl,
        hw,
        [(c * cx - s * cy + 1.0, s * cx + c * cy - 2.0)],
        [r],
    )[0]
    flipped = box_disc_gap(x, y, th + math.pi, hl, hw, [(cx, cy)], [r])[0]
    assert turned == pytest.approx(gap, abs=1e-9)
    assert flipped == pytest.approx(gap, abs=1e-9)


def test_vectorised_over_poses_and_obstacles() -> None:
    centres = np.array([[1.0, 0.0], [0.0, 1.0], [-2.0, 0.0]])
    r = np.array([0.1, 0.2, 0.3])
    xs, ys, ths = np.array([0.0, 0.5]), np.array([0.0, 0.0]), np.array([0.0, 1.0])
    many = box_disc_gap(xs, ys, ths, 0.3, 0.2, centres, r)
    assert many.shape == (2, 3)
    for i in range(2):
        for k in range(3):
            one = box_disc_gap(xs[i], ys[i], ths[i], 0.3, 0.2, centres[k : k + 1], r[k : k + 1])
            assert many[i, k] == one[0]
    moving = box_disc_gap(xs, ys, ths, 0.3, 0.2, np.stack([centres, centres + 1.0]), r)
    assert moving.shape == (2, 3)
    assert moving[0].tolist() == many[0].tolist()


def test_the_box_touches_where_its_inscribed_circle_would_not() -> None:
    """An obstacle off a corner of the Jackal: inside the box, outside the inscribed disc."""
    # Corner of the box at (0.254, 0.215); an obstacle of radius 0.075 centred just
    # beyond the corner along the diagonal touches the box's corner region.
    centre = (0.254 + 0.03, 0.215 + 0.03)
    gap = float(BOX.gaps(0.0, 0.0, 0.0, [centre], [0.075])[0])
    inscribed_gap = math.hypot(*centre) - 0.075 - BOX.inscribed
    assert gap < 0.0  # the box overlaps it
    assert inscribed_gap > 0.0  # the inscribed circle (radius 0.215 m) would not


def test_the_bounding_circle_touches_where_the_box_does_not() -> None:
    """An obstacle beside the Jackal's long side: inside the bounding circle, off the box."""
    centre = (0.0, 0.215 + 0.075 + 0.02)  # 2 cm off the side
    gap = float(BOX.gaps(0.0, 0.0, 0.0, [centre], [0.075])[0])
    bounding_gap = math.hypot(*centre) - 0.075 - BOX.radius
    assert gap == pytest.approx(0.02)
    assert bounding_gap < 0.0  # a circle of 0.3328 m would already collide
    # Turned by 90° the box's long side faces it, and the same obstacle is hit.
    assert float(BOX.gaps(0.0, 0.0, math.pi / 2, [centre], [0.075])[0]) < 0.0


def _jackal_scene(centre: tuple[float, float], theta: float = 0.0) -> Scenario:
    return scenario_from_mapping(
        {
            "name": "box",
            "robot": "jackal",
            "start": {"x": 0.0, "y": 0.0, "theta": theta},
            "goal": {"x": 5.0, "y": 0.0},
            "obstacles": [{"centre": list(centre), "radius": 0.075}],
        }
    )


def test_the_kinematic_plant_and_the_metrics_use_the_box() -> None:
    beside = _jackal_scene((0.0, 0.31))  # 2 cm off the long side
    plant = KinematicPlant()
    assert not plant.reset(beside).contact
    state = plant.step(Command(0.0, 4.0), 0.1)  # turning in place sweeps the corner into it
    for _ in range(5):
        state = plant.step(Command(0.0, 4.0), 0.1)
    assert state.contact
    # The metrics: the same pose, standing, is 2 cm clear; turned by 90°, overlapping.
    for theta, clear in ((0.0, True), (math.pi / 2, False)):
        samples = SimpleNamespace(
            t=np.array([0.0, 0.1]),
            xy=np.zeros((2, 2)),
            theta=np.full(2, theta),
            obstacles=np.array([[[0.0, 0.31]], [[0.0, 0.31]]]),
        )
        metrics = compute_metrics(samples, beside, reached=False)
        assert metrics.collided is not clear
        if clear:
            assert metrics.clearance_min_m == pytest.approx(0.02, abs=1e-9)


def test_scenario_validation_uses_the_box_at_the_start_heading() -> None:
    _jackal_scene((0.0, 0.31))  # clear of the side: accepted
    with pytest.raises(InputFileError, match=r"start.*box 0\.508 x 0\.43 m"):
        _jackal_scene((0.0, 0.31), theta=math.pi / 2)  # the nose is in it


def _beside() -> ObstacleView:
    """One 0.075 m obstacle 2 cm off the Jackal's left side (robot at the origin, facing +x)."""
    return ObstacleView(((0.0, 0.31),), (0.075,), ((0.0, 0.0),))


def test_the_shield_judges_the_box() -> None:
    scene = _jackal_scene((0.0, 0.31))
    planner = make_planner("iapf-robust", scene)
    shield = planner.shield
    assert shield.motion.box == BOX
    still = Pose(0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    ahead = Command(0.5, 0.0)  # slides along the obstacle, 2 cm clear all the way
    assert shield.filter(still, ahead, _beside()) == ahead
    spin = Command(0.0, 2.0)  # the corner swings into the obstacle
    assert shield.filter(still, spin, _beside()) != spin
    # The roll-out of the straight run keeps the box 2 cm clear; the bounding circle
    # would call the same run a collision from its first step.
    rows, nearest = shield.near(still, _beside(), 0.5)
    assert nearest == pytest.approx(0.02)
    assert rollout_one(still, ahead, rows, shield.motion, shield.params) == pytest.approx(0.02)
    circle = Shield(dataclasses.replace(shield.motion, half_length=0.0, half_width=0.0))
    rows, nearest = circle.near(still, _beside(), 0.5)
    assert nearest < 0.0
    assert rollout_one(still, ahead, rows, circle.motion, circle.params) < 0.0


def test_dwa_judges_the_box_along_its_arcs() -> None:
    scene = _jackal_scene((0.0, 0.31))
    planner = make_planner("dwa", scene)
    assert planner.box == BOX
    xs, ys = np.zeros((1, 2)), np.zeros((1, 2))
    when = np.zeros((1, 2))
    thetas = np.array([[0.0, math.pi / 2]])  # along the obstacle, then nose into it
    gaps = planner._clearance(xs, ys, when, _beside(), thetas)
    assert gaps[0, 0] == pytest.approx(0.02 - planner.params.safety)
    assert gaps[0, 1] < 0.0
    outline_only = dataclasses.replace(planner.motion, half_length=0.0, half_width=0.0)
    circle = dwa.DwaPlanner(outline_only, scene.controller, planner.params)
    assert circle._clearance(xs, ys, when, _beside())[0, 0] < 0.0  # the circle: no passage


def test_dwa_admits_a_pure_turn_only_while_the_box_stays_clear() -> None:
    planner = make_planner("dwa", _jackal_scene((0.0, 0.31)))
    still = Pose(0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    turns = np.array([-1.0, 0.0, 1.0])
    # Either way round, a corner (0.333 m out) sweeps through the obstacle 0.235 m off.
    assert planner._spin_clear(still, turns, _beside()).tolist() == [False, True, False]
    far = ObstacleView(((0.0, 1.0),), (0.075,), ((0.0, 0.0),))
    assert planner._spin_clear(still, turns, far).tolist() == [True, True, True]
    # So, standing there, it never chooses to turn in place.
    command = planner.choose(still, (0.0, 3.0), _beside())  # goal straight to the left
    assert command.v > 0.0 or command.omega == 0.0


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), count=st.integers(1, 60))
def test_dwa_decides_among_still_obstacles_as_against_every_one(seed: int, count: int) -> None:
    """The KD-tree pass over still obstacles (pairs within reach only) against every
    pose x every obstacle: the same gaps wherever the box touches, a positive gap
    wherever it does not, so the same arcs are hit and the same turns are clear."""
    rng = np.random.default_rng(seed)
    planner = make_planner("dwa", _jackal_scene((0.0, 0.31)))
    c = rng.uniform(-1.5, 1.5, (count, 2))
    r = rng.uniform(0.05, 0.3, count) + planner.params.safety
    xs, ys = rng.uniform(-1.0, 1.0, (2, 9, 7))
    thetas = rng.uniform(-math.pi, math.pi, (9, 7))
    fast = planner._still_box_clearance(xs, ys, thetas, c, r)
    dense = BOX.gaps(xs, ys, thetas, c, r).min(axis=-1)
    touching = dense <= 0.0
    assert np.array_equal(fast[touching], dense[touching])
    assert np.all(fast[~touching] > 0.0)
    assert np.all(fast >= dense)
