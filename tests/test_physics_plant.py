"""BulletPlant: rates, pose read-back, contact, clearance, faults, determinism."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

from iapf.analysis.deviation import compare_runs, discrete_frechet
from iapf.core.control import Command
from iapf.sim.loop import Reason, simulate
from iapf.sim.plant import KinematicPlant
from iapf.world.scenario import Scenario, scenario_from_mapping

pytestmark = pytest.mark.physics
BulletPlant = pytest.importorskip("iapf.physics.bullet_plant").BulletPlant
SCAN_UP_TO = pytest.importorskip("iapf.physics.world").SCAN_UP_TO


def scene(**overrides: Any) -> Scenario:
    """A short open-field run (4 m straight ahead) unless overridden."""
    data: dict[str, Any] = {
        "name": "straight",
        "start": {"x": 0.0, "y": 0.0, "theta": 0.0},
        "goal": {"x": 4.0, "y": 0.0},
        "simulation": {"time_limit": 30.0},
    }
    data.update(overrides)
    return scenario_from_mapping(data)


def offset_obstacle() -> Scenario:
    return scene(name="offset", obstacles=[{"centre": [2.0, 0.45], "radius": 0.3}])


def run_bullet(scenario: Scenario, planner: str = "tapf") -> Any:
    with BulletPlant() as plant:
        return simulate(scenario, planner, plant)


def test_control_period_must_be_a_multiple_of_the_physics_step() -> None:
    bad = scene(simulation={"dt": 0.01}, physics={"physics_dt": 0.003})
    with (
        BulletPlant() as plant,
        pytest.raises(ValueError, match=r"simulation.dt.*physics.physics_dt"),
    ):
        plant.reset(bad)


def test_reset_reads_the_start_pose_back() -> None:
    scenario = scene(start={"x": 1.0, "y": -2.0, "theta": 2.5}, goal={"x": 5.0, "y": 0.0})
    with BulletPlant() as plant:
        state = plant.reset(scenario)
    assert (state.x, state.y, state.theta, state.t) == pytest.approx(
        (1.0, -2.0, 2.5, 0.0), abs=1e-6
    )
    assert not state.contact
    assert state.fault is None


@pytest.mark.parametrize(("v", "omega"), [(0.3, 0.0), (0.0, 1.0), (0.0, -1.0), (0.3, 0.5)])
def test_open_loop_commands_follow_the_unicycle(v: float, omega: float) -> None:
    scenario = scene()
    ideal, physics = KinematicPlant(), BulletPlant()
    try:
        a, b = [ideal.reset(scenario)], [physics.reset(scenario)]
        for _ in range(300):  # 3 s
            a.append(ideal.step(Command(v, omega), 0.01))
            b.append(physics.step(Command(v, omega), 0.01))
    finally:
        physics.close()
    pa = np.array([(s.x, s.y) for s in a])
    pb = np.array([(s.x, s.y) for s in b])
    assert discrete_frechet(pa, pb) < 0.03
    heading = math.remainder(b[-1].theta - a[-1].theta, math.tau)
    assert abs(heading) < 0.05
    assert all(s.fault is None and not s.contact for s in b)


def test_straight_run_matches_the_ideal_run() -> None:
    scenario = scene()
    ideal = simulate(scenario, "tapf", KinematicPlant())
    physics = run_bullet(scenario)
    assert ideal.reason is physics.reason is Reason.REACHED
    diff = compare_runs(ideal, physics)
    assert diff.frechet_m < 0.02
    assert abs(diff.time_to_goal_delta_s) < 0.3


def test_offset_obstacle_is_avoided_like_the_ideal_run() -> None:
    scenario = offset_obstacle()
    ideal = simulate(scenario, "tapf", KinematicPlant())
    physics = run_bullet(scenario)
    assert ideal.reason is Reason.REACHED, ideal.message
    assert physics.reason is Reason.REACHED, physics.message
    assert not physics.metrics.collided
    assert compare_runs(ideal, physics).frechet_m < 0.10


def test_driving_into_an_obstacle_is_a_collision() -> None:
    wall = scene(
        name="wall", obstacles=[{"centre": [1.0, 0.0], "radius": 0.3}], goal={"x": 3.0, "y": 0.0}
    )
    with BulletPlant() as plant:
        state = plant.reset(wall)
        for _ in range(400):
            state = plant.step(Command(0.4, 0.0), 0.01)
            if state.contact:
                break
    assert state.contact
    # Contact comes when the chassis (footprint radius) touches the cylinder.
    gap = math.hypot(state.x - 1.0, state.y) - 0.3 - wall.robot.footprint_radius
    assert abs(gap) < 0.01


@pytest.mark.parametrize("where", [(1.0, 0.0), (1.5, 1.2), (-0.8, -0.9)])
def test_clearance_from_closest_points_matches_circle_geometry(where: tuple[float, float]) -> None:
    obstacles = [{"centre": [2.0, 0.0], "radius": 0.5}, {"centre": [-1.0, 2.0], "radius": 0.3}]
    scenario = scene(start={"x": where[0], "y": where[1], "theta": 0.7}, obstacles=obstacles)
    with BulletPlant() as plant:
        state = plant.reset(scenario)
        measured = plant.clearance()
    analytic = min(
        math.hypot(state.x - cx, state.y - cy) - r - scenario.robot.footprint_radius
        for (cx, cy), r in ((o.centre, o.radius) for o in scenario.obstacles)
    )
    assert measured == pytest.approx(analytic, abs=1e-3)


def test_moving_obstacles_follow_their_motion() -> None:
    scenario = scene(obstacles=[{"centre": [3.0, 2.0], "radius": 0.3, "velocity": [-0.2, 0.1]}])
    with BulletPlant() as plant:
        plant.reset(scenario)
        for _ in range(100):
            plant.step(Command(0.0, 0.0), 0.01)
        import pybullet as p  # only to look at the world the plant built

        world = plant.world
        pos, _ = p.getBasePositionAndOrientation(world.obstacles[0], physicsClientId=world.client)
        velocity, _ = p.getBaseVelocity(world.obstacles[0], physicsClientId=world.client)
    assert pos[:2] == pytest.approx(scenario.obstacle_positions(1.0)[0], abs=1e-9)
    # A kinematic body: it moves with its velocity, so a contact sees that velocity.
    assert velocity == pytest.approx((-0.2, 0.1, 0.0), abs=1e-12)


def test_same_scenario_twice_is_bit_identical() -> None:
    obstacles = [
        {"centre": [2.0, 0.45], "radius": 0.3},
        {"centre": [3.0, -1.5], "radius": 0.3, "velocity": [0.0, 0.05]},  # moving
    ]
    scenario = scene(name="twice", obstacles=obstacles, simulation={"time_limit": 8.0})
    with BulletPlant() as plant:
        first = simulate(scenario, "tapf", plant)
        second = simulate(scenario, "tapf", plant)  # same client, world rebuilt
    third = run_bullet(scenario)  # a fresh client
    for other in (second, third):
        for name in ("t", "x", "y", "theta", "v", "omega"):
            a, b = getattr(first.trajectory, name), getattr(other.trajectory, name)
            assert a.shape == b.shape
            assert a.tobytes() == b.tobytes(), name


def test_diagnostics_report_slip_tilt_and_steps() -> None:
    scenario = scene()
    with BulletPlant() as plant:
        result = simulate(scenario, "tapf", plant)
        diag = plant.diagnostics
    per_step = round(scenario.simulation.dt / scenario.physics.physics_dt)
    assert diag.physics_steps == per_step * result.metrics.steps
    assert diag.peak_tilt_rad < 0.05
    assert 0.0 < diag.peak_slip_m_s < 1.0


@pytest.mark.parametrize(
    "obstacle",
    [
        {"centre": [1.0, 0.05], "radius": 0.3},  # static, driven into
        {"centre": [1.2, 1.5], "radius": 0.3, "velocity": [0.0, -0.6]},  # moving, crossing
    ],
)
def test_contacts_queried_near_obstacles_match_the_full_query(obstacle: dict[str, Any]) -> None:
    """The read-back asks for contacts only with obstacles close enough to touch; at every
    step, before, during and after a contact, it agrees with asking for all of them."""
    scenario = scene(obstacles=[obstacle], goal={"x": 3.0, "y": 0.0})
    seen = []
    with BulletPlant() as plant:
        plant.reset(scenario)
        readback = plant._readback
        for _ in range(300):
            state = plant.step(Command(0.4, 0.0), 0.01)
            near = readback._near_touching(state.x, state.y, state.t)
            seen.append((near, readback._touching()))
    assert any(full for _, full in seen), "the robot never touched the obstacle"
    assert all(not full for _, full in seen[:20]), "contact from the start: nothing tested"
    assert [near for near, _ in seen] == [full for _, full in seen]


@pytest.mark.parametrize("count", [3, 40])  # bodies of their own, and static fields of 16
def test_obstacles_meet_the_robot_only_not_the_ground(count: int) -> None:
    """Every cylinder stands on the ground; a pair of the two is work for Bullet's
    narrowphase each step and nothing else (two immovable bodies). The static fields'
    filter leaves them no contact with the ground; obstacles of their own keep
    PyBullet's default filter (their contacts with the ground are there). The chassis
    meets both."""
    pb = pytest.importorskip("pybullet")
    row = [
        {"centre": [1.5 + 0.2 * (k % 20), 1.0 + 0.2 * (k // 20)], "radius": 0.075}
        for k in range(count)
    ]
    ahead = scene(obstacles=[{"centre": [0.6, 0.0], "radius": 0.1}, *row])
    plant = BulletPlant()
    try:
        plant.reset(ahead)
        state = None
        for _ in range(300):
            state = plant.step(Command(0.3, 0.0), ahead.simulation.dt)
            if state.contact:
                break
        world = plant.world
        assert state is not None
        assert state.contact  # the chassis met the first cylinder
        grounded = [
            body
            for body in dict.fromkeys(world.obstacles)
            if pb.getContactPoints(body, world.ground, physicsClientId=world.client)
        ]
        # 40 + 1 cylinders: static fields, none on the ground; 3 + 1: bodies of their own.
        assert len(grounded) == (0 if count > SCAN_UP_TO else count + 1)
    finally:
        plant.close()
