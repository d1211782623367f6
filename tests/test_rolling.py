"""Rolling resistance and reflected rotor inertia from the spec, the same in both engines.

The coast-down checks compare each engine with the spec's own figure
(:func:`iapf.drive.rolling.coast_down_deceleration`) and with each other; the same check
run on a robot whose rolling resistance is removed says no. The launch checks do the
same for the rotor inertia reflected through the gearbox: with it left out of the
prediction, or out of the engines, they fail.
"""

from __future__ import annotations

import math
from dataclasses import asdict
from typing import Any

import pytest
from hypothesis import given
from hypothesis import strategies as st

from iapf.core.control import Command
from iapf.drive.rolling import (
    CREEP_SPEED,
    HeldTorque,
    RollingResistance,
    coast_down_deceleration,
    equivalent_mass,
    fit_deceleration,
    launch_acceleration,
    measure_coast_down,
    measure_launch,
    static_loads,
    total_mass,
)
from iapf.world.robot import RobotSpec, load_robot_spec
from iapf.world.scenario import Scenario, scenario_from_mapping

pytestmark = pytest.mark.physics
pytest.importorskip("pybullet")
pytest.importorskip("mujoco")

from iapf.physics.bullet_plant import BulletPlant  # noqa: E402
from iapf.physics_mujoco.plant import MujocoPlant  # noqa: E402

GRAVITY = 9.81
#: The issue's tolerance: each engine within 10 % of the spec, and of each other.
TOLERANCE = 0.10
ROBOTS = ("diffbot", "turtlebot3_burger", "jackal")


def open_floor(robot: str | dict[str, Any]) -> Scenario:
    """An empty floor with the robot heading off-axis (so the fit sees x and y)."""
    return scenario_from_mapping(
        {
            "name": "coast",
            "robot": robot,
            "start": {"x": 0.0, "y": 0.0, "theta": 0.3},
            "goal": {"x": 40.0, "y": 12.0},
            "simulation": {"time_limit": 60.0},
        }
    )


def within(measured: float, expected: float) -> bool:
    return abs(measured - expected) <= TOLERANCE * abs(expected)


@pytest.mark.parametrize("robot", ROBOTS)
def test_coast_down_matches_the_spec_in_both_engines(robot: str) -> None:
    scenario = open_floor(robot)
    expected = coast_down_deceleration(scenario.robot, GRAVITY)
    with BulletPlant() as bullet:
        in_bullet = measure_coast_down(bullet, scenario)
    with MujocoPlant() as mujoco_plant:
        in_mujoco = measure_coast_down(mujoco_plant, scenario)
    assert within(in_bullet, expected), (in_bullet, expected)
    assert within(in_mujoco, expected), (in_mujoco, expected)
    assert within(in_bullet, in_mujoco), (in_bullet, in_mujoco)


@pytest.mark.parametrize("plant_type", [BulletPlant, MujocoPlant])
def test_coast_down_check_fails_without_the_rolling_resistance(
    plant_type: type[BulletPlant] | type[MujocoPlant],
) -> None:
    spec = load_robot_spec("diffbot")
    expected = coast_down_deceleration(spec, GRAVITY)
    frictionless = asdict(spec) | {"wheel_rolling_friction": 0.0, "caster_rolling_friction": 0.0}
    with plant_type() as plant:
        measured = measure_coast_down(plant, open_floor(frictionless))
    assert not within(measured, expected)
    assert abs(measured) < 0.1 * expected


def test_caster_resistance_alone_is_realised() -> None:
    """Only the caster resists: both engines see its share, not the whole spec's."""
    spec = load_robot_spec("diffbot")
    caster_only = asdict(spec) | {"wheel_rolling_friction": 0.0}
    scenario = open_floor(caster_only)
    expected = coast_down_deceleration(scenario.robot, GRAVITY)
    assert 0.0 < expected < 0.5 * coast_down_deceleration(spec, GRAVITY)
    for plant_type in (BulletPlant, MujocoPlant):
        with plant_type() as plant:
            assert within(measure_coast_down(plant, scenario), expected)


def test_static_loads_are_the_contact_forces_both_engines_find_at_rest() -> None:
    """The loads the rolling resistance uses are the engines' own normal forces.

    Bullet reports a substep's impulse over the whole call's time step (half the
    weight here), so its forces are compared as shares of their total; MuJoCo's as
    they are.
    """
    import mujoco
    import numpy as np
    import pybullet as p

    scenario = open_floor("diffbot")
    weight = total_mass(scenario.robot) * scenario.physics.gravity
    loads = static_loads(scenario.robot, scenario.physics.gravity)
    dt = scenario.simulation.dt
    with BulletPlant() as bullet:
        bullet.reset(scenario)
        for _ in range(round(1.0 / dt)):
            bullet.step(Command(0.0, 0.0), dt)
        world = bullet.world
        normal: dict[int, float] = {}
        for point in p.getContactPoints(world.robot, world.ground, physicsClientId=world.client):
            normal[point[3]] = normal.get(point[3], 0.0) + point[9]
    total = sum(normal.values())
    left, right = world.wheels
    assert world.rear_caster is not None
    # Bullet's solver splits the axle's share unevenly between the wheels (about
    # 48 / 40 % here); the axle's total is the moment balance's.
    wheels = (normal[left] + normal[right]) / total
    assert wheels == pytest.approx(2 * loads.wheel / weight, abs=0.01)
    assert normal[world.rear_caster] / total == pytest.approx(loads.caster / weight, abs=0.01)
    with MujocoPlant() as plant:
        plant.reset(scenario)
        for _ in range(round(1.0 / dt)):
            plant.step(Command(0.0, 0.0), dt)
        model, data = plant._model, plant._data
        force, by_geom = np.zeros(6), {}
        for k in range(data.ncon):
            mujoco.mj_contactForce(model, data, k, force)
            name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_GEOM, data.contact[k].geom2)
            by_geom[name] = by_geom.get(name, 0.0) + float(force[0])
    assert by_geom["left_wheel"] == pytest.approx(loads.wheel, rel=0.02)
    assert by_geom["right_wheel"] == pytest.approx(loads.wheel, rel=0.02)
    assert by_geom["rear_caster"] == pytest.approx(loads.caster, rel=0.02)


@pytest.mark.parametrize("robot", ROBOTS)
def test_static_loads_carry_the_whole_weight(robot: str) -> None:
    spec = load_robot_spec(robot)
    loads = static_loads(spec, GRAVITY)
    assert loads.wheels * loads.wheel + loads.caster == pytest.approx(total_mass(spec) * GRAVITY)
    assert (loads.caster > 0.0) == (spec.drive == "differential")


def test_resistance_opposes_motion_and_vanishes_at_rest() -> None:
    spec = load_robot_spec("diffbot")
    rolling = RollingResistance(spec, GRAVITY)
    fast = 10 * CREEP_SPEED / spec.wheel_radius
    ahead = rolling.wheel_torques([0.0, 0.0], (fast, -fast))
    assert ahead[0] < 0.0 < ahead[1]
    assert rolling.wheel_torques([0.3, -0.2], (0.0, 0.0)) == [0.3, -0.2]
    fx, fy = rolling.caster(0.3, -0.4)
    assert fx < 0.0 < fy
    assert math.hypot(fx, fy) == pytest.approx(rolling.caster_force)
    assert rolling.caster(0.0, 0.0) == (0.0, 0.0)
    assert HeldTorque().update((5.0, 5.0), (0.0, 0.0)) == [0.0, 0.0]
    assert HeldTorque(0.2).update((0.0, 0.0), (3.0, 3.0)) == [0.2, 0.2]


@given(
    slope=st.floats(-3.0, 3.0),
    offset=st.floats(-2.0, 2.0),
    count=st.integers(2, 50),
)
def test_fit_recovers_a_straight_line(slope: float, offset: float, count: int) -> None:
    times = [0.01 * k for k in range(count)]
    speeds = [offset + slope * t for t in times]
    assert fit_deceleration(times, speeds) == pytest.approx(-slope, abs=1e-6)


def test_fit_refuses_a_single_sample() -> None:
    with pytest.raises(ValueError, match="two or more"):
        fit_deceleration([0.0], [1.0])


def test_spec_deceleration_grows_with_the_lever_arms() -> None:
    spec = load_robot_spec("diffbot")
    doubled = RobotSpec(
        **(
            asdict(spec)
            | {
                "wheel_rolling_friction": 2 * spec.wheel_rolling_friction,
                "caster_rolling_friction": 2 * spec.caster_rolling_friction,
            }
        )
    )
    assert coast_down_deceleration(doubled, GRAVITY) == pytest.approx(
        2 * coast_down_deceleration(spec, GRAVITY)
    )


@pytest.mark.parametrize("plant_type", [BulletPlant, MujocoPlant])
def test_reflected_rotor_inertia_slows_the_launch_as_predicted(
    plant_type: type[BulletPlant] | type[MujocoPlant],
) -> None:
    spec = load_robot_spec("diffbot")
    torque = 0.1  # N*m per wheel: a launch well inside traction (about 0.5 m/s^2)
    predicted = launch_acceleration(spec, GRAVITY, torque)
    without = asdict(spec) | {"rotor_inertia": 0.0}
    predicted_without = launch_acceleration(RobotSpec(**without), GRAVITY, torque)
    assert predicted < 0.75 * predicted_without  # the rotor is a third of the mass
    with plant_type() as plant:
        measured = measure_launch(plant, open_floor("diffbot"), torque)
        measured_without = measure_launch(plant, open_floor(without), torque)
    assert within(measured, predicted), (measured, predicted)
    assert not within(measured, predicted_without)  # the rotor-free figure says no
    assert within(measured_without, predicted_without), (measured_without, predicted_without)


def test_reflected_inertia_is_the_gear_ratio_squared() -> None:
    spec = load_robot_spec("diffbot")
    doubled = RobotSpec(**(asdict(spec) | {"gear_ratio": 2 * spec.gear_ratio}))
    assert doubled.reflected_inertia == pytest.approx(4 * spec.reflected_inertia)
    assert equivalent_mass(doubled) > equivalent_mass(spec) > total_mass(spec)
