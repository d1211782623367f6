"""What the planner sees: ground truth, wheel odometry, latency; and the drift reported."""

from __future__ import annotations

import math
from functools import cache
from typing import Any

import pytest

from iapf.analysis.agreement import judge_agreement
from iapf.core.control import Command
from iapf.core.kinematics import unicycle_step
from iapf.sim.loop import RunResult, simulate
from iapf.sim.plant import KinematicPlant
from iapf.sim.sensing import PoseSensor
from iapf.world.robot import load_robot_spec
from iapf.world.scenario import resolve_scenario
from iapf.world.settings import PhysicsParams

SPEC = load_robot_spec()
DT = 0.01


def _drive(sensor: PoseSensor, v: float, omega: float, steps: int) -> list[tuple[Any, Any]]:
    """Drive the true unicycle; feed the sensor exact encoder angles; (truth, sensed) pairs."""
    pose, angles = (0.0, 0.0, 0.0), (0.0, 0.0)
    sensor.reset(pose, angles)
    r, half = SPEC.wheel_radius, SPEC.track / 2
    out = []
    for _ in range(steps):
        pose = unicycle_step(*pose, v, omega, DT)
        angles = (
            angles[0] + (v - omega * half) / r * DT,
            angles[1] + (v + omega * half) / r * DT,
        )
        out.append((pose, sensor.update(pose, angles)))
    return out


def test_truth_is_passed_through_and_inactive() -> None:
    sensor = PoseSensor(PhysicsParams(), SPEC, DT)
    assert not sensor.active
    truth, sensed = _drive(sensor, 0.3, 0.2, 50)[-1]
    assert sensed == truth
    assert sensor.extras() == {}


def test_exact_encoders_reproduce_the_unicycle() -> None:
    sensor = PoseSensor(PhysicsParams(pose_source="odometry"), SPEC, DT)
    truth, sensed = _drive(sensor, 0.3, 0.4, 500)[-1]
    assert sensed == pytest.approx(truth, abs=1e-9)
    assert sensor.extras()["odometry_drift_m"] < 1e-9


def test_noisy_encoders_drift_repeatably() -> None:
    noisy = PhysicsParams(pose_source="odometry", odometry_noise=0.05, sensing_seed=7)
    first = _drive(PoseSensor(noisy, SPEC, DT), 0.3, 0.4, 500)[-1][1]
    sensor = PoseSensor(noisy, SPEC, DT)
    again = _drive(sensor, 0.3, 0.4, 500)[-1][1]
    assert first == again
    assert sensor.extras()["odometry_drift_peak_m"] > 0.01
    other = PhysicsParams(pose_source="odometry", odometry_noise=0.05, sensing_seed=8)
    assert _drive(PoseSensor(other, SPEC, DT), 0.3, 0.4, 500)[-1][1] != first


def test_latency_shows_the_pose_of_steps_ago() -> None:
    sensor = PoseSensor(PhysicsParams(sensing_latency=0.05), SPEC, DT)
    assert sensor.active
    pairs = _drive(sensor, 0.3, 0.0, 20)
    assert pairs[0][1] == (0.0, 0.0, 0.0)  # nothing newer than the start has arrived
    for k in range(5, 20):
        assert pairs[k][1] == pairs[k - 5][0]


@cache
def _en1(**physics: Any) -> tuple[RunResult, RunResult]:
    bullet = pytest.importorskip("iapf.physics.bullet_plant").BulletPlant
    scenario = resolve_scenario("EN1")
    params = PhysicsParams(**{**scenario.physics.__dict__, **physics})
    scenario = scenario.model_copy(update={"physics": params})
    with bullet() as plant:
        return simulate(scenario, "iapf", KinematicPlant()), simulate(scenario, "iapf", plant)


@pytest.mark.physics
def test_odometry_run_reports_its_drift_and_its_twin_sees_the_same() -> None:
    ideal, clean = _en1(pose_source="odometry")
    assert clean.extras["odometry_drift_m"] < 0.10
    # the outcome is judged on the true pose: reached exactly when truly within tolerance
    tolerance = resolve_scenario("EN1").controller.goal_tolerance
    assert clean.success == (clean.metrics.e_rg_m <= tolerance)
    assert "sensed" in clean.message
    ideal, noisy = _en1(pose_source="odometry", odometry_noise=0.1)
    assert noisy.extras["odometry_drift_peak_m"] > 0.3
    # The robot stops where it believes the goal is: the true miss is the drift.
    assert noisy.metrics.e_rg_m == pytest.approx(noisy.extras["odometry_drift_m"], abs=0.11)
    assert math.isfinite(noisy.metrics.d_min_m)
    # The ideal twin dead-reckons with the same noise, so what differs is contact only:
    assert ideal.extras["odometry_drift_peak_m"] > 0.3
    assert judge_agreement(ideal, noisy).agrees
    # ...while sensing itself, ideal with the truth against ideal with odometry, shows.
    truth, _ = _en1()
    assert not judge_agreement(truth, ideal).agrees


def test_the_kinematic_twin_senses_as_the_robot_does() -> None:
    scenario = resolve_scenario("EN1")
    late = scenario.model_copy(
        update={"physics": PhysicsParams(**{**scenario.physics.__dict__, "sensing_latency": 0.3})}
    )
    plant = KinematicPlant()
    state = plant.reset(late)
    assert state.sensed == (scenario.start.x, scenario.start.y, scenario.start.theta)
    for _ in range(round(0.3 / late.simulation.dt)):
        state = plant.step(Command(0.2, 0.0), late.simulation.dt)
    assert state.sensed is not None
    assert state.sensed[0] == pytest.approx(scenario.start.x)  # nothing newer has arrived
    assert state.x > scenario.start.x + 0.03  # while the robot itself has moved on
    # With the truth it reports no sensed pose, as before.
    assert KinematicPlant().reset(scenario).sensed is None
    # The delayed ideal runs differ from the undelayed ideal: sensing is not contact.
    prompt = simulate(scenario, "iapf", KinematicPlant())
    delayed = simulate(late, "iapf", KinematicPlant())
    assert judge_agreement(prompt, delayed).disagrees
