"""The collision shield and the swept (capsule) obstacles of ``iapf-robust``."""

from __future__ import annotations

import math
from typing import ClassVar

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from iapf.core.clearance import build_geometry, segment_distance
from iapf.core.control import Command, ControllerParams
from iapf.core.planning import ObstacleView, Output, Pose
from iapf.core.shield import Motion, Shield, ShieldParams, rollout_clearance, rollout_one
from iapf.sim.loop import simulate
from iapf.sim.plant import KinematicPlant
from iapf.world.robot import load_robot_spec
from iapf.world.scenario import Goal, Obstacle, Scenario, resolve_scenario
from iapf.world.scenario import Pose as StartPose

#: The bundled diffbot's limits under the default controller.
MOTION = load_robot_spec("diffbot").motion(ControllerParams())


def _view(*obstacles: tuple[float, float, float, float, float]) -> ObstacleView:
    """Obstacles as (x, y, r, vx, vy)."""
    return ObstacleView(
        tuple((x, y) for x, y, _, _, _ in obstacles),
        tuple(r for _, _, r, _, _ in obstacles),
        tuple((vx, vy) for _, _, _, vx, vy in obstacles),
    )


def _worst(pose: Pose, command: Command, view: ObstacleView) -> float:
    rows, _ = Shield(MOTION).near(pose, view, 10.0)
    v, w = np.array([command.v]), np.array([command.omega])
    return float(rollout_clearance(pose, v, w, np.asarray(rows), MOTION, ShieldParams())[0])


def test_a_clear_command_passes_unchanged() -> None:
    pose = Pose(0.0, 0.0, 0.0, v=0.5)
    view = _view((0.0, 3.0, 0.5, 0.0, 0.0))  # beside the path, 2.3 m clear
    wanted = Command(0.5, 0.1)
    assert Shield(MOTION).filter(pose, wanted, view) == wanted


def test_driving_into_a_still_obstacle_is_overridden() -> None:
    pose = Pose(0.0, 0.0, 0.0, v=0.5)
    view = _view((1.0, 0.0, 0.3, 0.0, 0.0))  # 0.5 m ahead of the footprint
    wanted = Command(0.5, 0.0)
    assert _worst(pose, wanted, view) < 0.0  # the check says no to this command
    sent = Shield(MOTION).filter(pose, wanted, view)
    assert sent != wanted
    assert _worst(pose, sent, view) >= ShieldParams().margin


def test_a_robot_standing_in_a_moving_obstacles_path_moves_out() -> None:
    pose = Pose(0.0, 0.0, math.pi / 2)  # standing, facing across the obstacle's path
    view = _view((1.0, 0.0, 0.3, -0.4, 0.0))  # comes head-on at 0.4 m/s
    wanted = Command(0.0, 0.0)
    assert _worst(pose, wanted, view) < 0.0
    sent = Shield(MOTION).filter(pose, wanted, view)
    assert sent.v != 0.0
    assert _worst(pose, sent, view) >= ShieldParams().margin


class _StraightToGoal:
    """Drives at the goal at full speed, blind to obstacles (a stub planner)."""

    name = "straight"
    output: ClassVar[Output] = "command"

    def __init__(self, shield: Shield | None) -> None:
        self.shield = shield

    def command(self, pose: Pose, goal: tuple[float, float], obstacles: ObstacleView) -> Command:
        bearing = math.atan2(goal[1] - pose.y, goal[0] - pose.x)
        turn = math.remainder(bearing - pose.theta, math.tau)
        wanted = Command(0.5 * max(0.0, math.cos(turn)), 2.0 * turn)
        return wanted if self.shield is None else self.shield.filter(pose, wanted, obstacles)


def _crossing() -> Scenario:
    # An obstacle crosses the start-goal line where the robot will be at t = 10 s.
    return resolve_scenario("EN1").model_copy(
        update={
            "name": "crossing",
            "start": StartPose(x=0.0, y=0.0, theta=0.0),
            "goal": Goal(x=9.0, y=0.0),
            "obstacles": (Obstacle(centre=(5.0, -1.0), radius=0.4, velocity=(0.0, 0.1)),),
        }
    )


def test_the_shield_turns_a_collision_into_a_pass() -> None:
    scenario = _crossing()
    blind = simulate(scenario, _StraightToGoal(None), KinematicPlant())
    assert blind.reason.value == "collision"  # the scene is a real test
    shielded = simulate(scenario, _StraightToGoal(Shield(MOTION)), KinematicPlant())
    assert shielded.reason.value == "reached", shielded.message
    assert shielded.metrics.clearance_min_m > 0.0


def test_a_closing_gap_is_closed_and_a_still_one_is_open() -> None:
    goal = (10.0, 0.0)
    # Inflated radius 0.75 each; 1.7 m apart leaves a 0.2 m passage.
    centres = [(5.0, -0.85), (5.0, 0.85)]
    still = build_geometry(centres, [0.5, 0.5], 0.2, 0.05, (0.3, 1.0), goal)
    closing = build_geometry(
        centres, [0.5, 0.5], 0.2, 0.05, (0.3, 1.0), goal, sweeps=[(0.0, 0.4), (0.0, 0.0)]
    )
    leaving = build_geometry(
        centres, [0.5, 0.5], 0.2, 0.05, (0.3, 1.0), goal, sweeps=[(0.0, -0.4), (0.0, 0.0)]
    )
    assert still.cluster[0] != still.cluster[1]
    assert closing.cluster[0] == closing.cluster[1]
    assert leaving.cluster[0] != leaving.cluster[1]
    # The capsule's clearance is measured to its nearest point, its far end included.
    assert math.isclose(closing.clearance(0, 5.0, 1.0), 1.0 - (-0.45) - 0.75)


points = st.tuples(st.floats(-5, 5), st.floats(-5, 5))


@settings(max_examples=200, deadline=None)
@given(points, points, points, points)
def test_segment_distance_is_the_nearest_pair_of_points(
    a: tuple[float, float],
    da: tuple[float, float],
    b: tuple[float, float],
    db: tuple[float, float],
) -> None:
    s = np.linspace(0.0, 1.0, 401)
    pa = np.array(a) + s[:, None] * np.array(da)
    pb = np.array(b) + s[:, None] * np.array(db)
    sampled = float(np.min(np.hypot(*(pa[:, None, :] - pb[None, :, :]).transpose(2, 0, 1))))
    exact = segment_distance(a, da, b, db)
    step = (math.hypot(*da) + math.hypot(*db)) / 400.0
    assert exact <= sampled + 1e-9
    assert exact >= sampled - step - 1e-9


speeds = st.floats(-0.5, 0.5)
turns = st.floats(-2.0, 2.0)


@settings(max_examples=100, deadline=None)
@given(points, st.floats(-math.pi, math.pi), speeds, turns, speeds, turns, points, points)
def test_the_float_roll_out_is_the_array_roll_out(
    start: tuple[float, float],
    theta: float,
    v0: float,
    w0: float,
    v: float,
    w: float,
    centre: tuple[float, float],
    velocity: tuple[float, float],
) -> None:
    # The shield checks the wanted command on floats and the fallback grid on arrays:
    # the two must judge a command alike.
    pose = Pose(start[0], start[1], theta, v0, w0)
    row = [centre[0], centre[1], 0.1 * velocity[0], 0.1 * velocity[1], 0.7]
    on_floats = rollout_one(pose, Command(v, w), [row], MOTION, ShieldParams())
    on_arrays = rollout_clearance(
        pose, np.array([v]), np.array([w]), np.array([row]), MOTION, ShieldParams()
    )
    assert math.isclose(on_floats, float(on_arrays[0]), rel_tol=1e-9, abs_tol=1e-9)


BOX = Motion(
    footprint=0.3328,
    v_max=2.0,
    omega_max=4.0,
    a_max=1.0,
    alpha_max=4.0,
    rim_speed=1.0,
    half_track=0.15,
    half_length=0.254,
    half_width=0.215,
)


@settings(max_examples=40, deadline=None)
@given(
    seed=st.integers(0, 10_000),
    count=st.integers(1, 12),
    moving=st.booleans(),
)
def test_the_box_rollout_is_the_worst_gap_over_its_samples(
    seed: int, count: int, moving: bool
) -> None:
    """The box roll-out measures every sample's gaps at once; each must be the gap of
    that sample's pose to the obstacles where they are then, and the result their least."""
    rng = np.random.default_rng(seed)
    pose = Pose(*rng.uniform(-1.0, 1.0, 3), rng.uniform(-0.5, 2.0), rng.uniform(-3, 3), 0.0)
    v, w = rng.uniform(-0.2, 2.0, 7), rng.uniform(-4.0, 4.0, 7)
    rows = np.column_stack(
        (
            rng.uniform(-2.0, 2.0, (count, 2)),
            rng.uniform(-1.0, 1.0, (count, 2)) * moving,
            rng.uniform(0.05, 0.3, count),
        )
    )
    params = ShieldParams(horizon=0.6)
    got = rollout_clearance(pose, v, w, rows, BOX, params)
    box = BOX.box
    assert box is not None
    n = math.ceil(params.horizon / params.step)
    dt = params.horizon / n
    for k in range(len(v)):
        x, y, th, cv, cw, worst = pose.x, pose.y, pose.theta, pose.v, pose.omega, math.inf
        for i in range(1, n + 1):
            cv += min(BOX.a_max * dt, max(-BOX.a_max * dt, v[k] - cv))
            cw += min(BOX.alpha_max * dt, max(-BOX.alpha_max * dt, w[k] - cw))
            th += cw * dt
            x += cv * math.cos(th) * dt
            y += cv * math.sin(th) * dt
            gaps = box.gaps(x, y, th, rows[:, 0:2] + rows[:, 2:4] * (i * dt), rows[:, 4])
            worst = min(worst, float(np.min(gaps)))
        assert got[k] == pytest.approx(worst, abs=1e-12)


def test_the_box_gaps_are_kept_for_one_pose_only() -> None:
    shield = Shield(BOX, ShieldParams())
    view = _view((1.0, 0.0, 0.1, 0.0, 0.0), (0.0, 1.5, 0.1, 0.0, 0.0))
    here = shield.box_gaps(Pose(0.0, 0.0, 0.0, 0.0, 0.0, 0.0), view)
    assert here.tolist() == pytest.approx([1.0 - 0.254 - 0.1, 1.5 - 0.215 - 0.1])
    turned = shield.box_gaps(Pose(0.0, 0.0, 0.5 * math.pi, 0.0, 0.0, 0.1), view)
    assert turned.tolist() == pytest.approx([1.0 - 0.215 - 0.1, 1.5 - 0.254 - 0.1])
    moved = _view((0.5, 0.0, 0.1, 0.0, 0.0), (0.0, 1.5, 0.1, 0.0, 0.0))
    assert shield.box_gaps(Pose(0.0, 0.0, 0.5 * math.pi, 0.0, 0.0, 0.1), moved)[0] == (
        pytest.approx(0.5 - 0.215 - 0.1)
    )


def test_keep_direction_turns_forward_where_the_nearest_escape_backs_off() -> None:
    # At rest, an obstacle ahead on the left; the wanted turn to the left runs into it.
    pose = Pose(0.0, 0.0, 0.0)
    view = _view((0.31, 0.58, 0.39, 0.0, 0.0))
    wanted = Command(0.3, 0.9)
    assert _worst(pose, wanted, view) < 0.0
    nearest = Shield(MOTION).filter(pose, wanted, view)
    onward = Shield(MOTION, ShieldParams(keep_direction=True)).filter(pose, wanted, view)
    assert nearest.v < 0.0  # the nearest safe command backs off ...
    assert onward.v > 0.0  # ... the one that keeps going forward turns away instead
    assert _worst(pose, onward, view) >= ShieldParams().margin


def test_keep_direction_still_backs_off_when_nothing_forward_is_safe() -> None:
    pose = Pose(0.0, 0.0, 0.0)
    view = _view((0.45, 0.0, 0.25, 0.0, 0.0))  # touching the footprint, dead ahead
    wanted = Command(0.3, 0.0)
    sent = Shield(MOTION, ShieldParams(keep_direction=True)).filter(pose, wanted, view)
    assert sent.v < 0.0
    assert _worst(pose, sent, view) >= 0.0


def test_a_step_of_the_control_period_sees_a_corner_the_still_scenes_step_misses() -> None:
    # The Jackal's box turning on the spot at its 4 rad/s limit: its front-left corner
    # (0.333 m out, at 40 degrees) cuts a small disc 12 degrees further round within
    # the first 0.05 s; at 0.1 s it has swept past, and at 0 s it had not arrived.
    # (Over 0.3 s: the front-right corner reaches the disc only after 0.4 s.)
    jackal = load_robot_spec("jackal").motion(ControllerParams())
    pose = Pose(0.0, 0.0, 0.0, omega=4.0)
    bearing = math.atan2(0.215, 0.254) + 0.2
    disc = np.array([[0.33 * math.cos(bearing), 0.33 * math.sin(bearing), 0.0, 0.0, 0.02]])
    spin = (np.array([0.0]), np.array([4.0]))
    coarse = rollout_clearance(pose, *spin, disc, jackal, ShieldParams(horizon=0.3, step=0.1))
    fine = rollout_clearance(pose, *spin, disc, jackal, ShieldParams(horizon=0.3, step=0.05))
    assert coarse[0] > 0.0  # every 0.1 s sample is clear ...
    assert fine[0] < 0.0  # ... the 0.05 s one after the start overlaps the disc
