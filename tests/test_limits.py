"""Command limits and the wheel drives: what both plants let through to the wheels."""

from __future__ import annotations

import dataclasses
import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from iapf.core.control import Command
from iapf.drive.motor import WheelDrives, torque_bound
from iapf.sim.limits import CommandLimiter
from iapf.sim.plant import KinematicPlant
from iapf.sim.wheels import WheelMapper
from iapf.world.robot import load_robot_spec
from iapf.world.scenario import scenario_from_mapping

SPEC = load_robot_spec()
DT = 0.01
request = st.tuples(st.floats(-5.0, 5.0), st.floats(-20.0, 20.0))


@given(st.lists(request, min_size=1, max_size=60))
def test_every_applied_command_is_within_every_limit(requests: list[tuple[float, float]]) -> None:
    limiter, mapper = CommandLimiter(SPEC), WheelMapper(SPEC)
    last = Command(0.0, 0.0)
    for v, omega in requests:
        applied = limiter(Command(v, omega), DT)
        assert abs(applied.v) <= SPEC.v_max + 1e-12
        assert abs(applied.omega) <= SPEC.omega_max + 1e-12
        assert abs(applied.v - last.v) <= SPEC.a_max * DT + 1e-12
        assert abs(applied.omega - last.omega) <= SPEC.alpha_max * DT + 1e-12
        wheels = mapper.to_wheels(applied.v, applied.omega)
        assert wheels.scale == 1.0  # already within the wheel-speed limit
        last = applied


def test_a_held_request_is_reached_and_kept() -> None:
    limiter = CommandLimiter(SPEC)
    for _ in range(200):
        applied = limiter(Command(0.4, 0.5), DT)
    assert applied == Command(0.4, 0.5)


def test_wheel_limit_keeps_the_curvature() -> None:
    slow = dataclasses.replace(SPEC, max_wheel_speed=5.0, a_max=100.0, alpha_max=100.0)
    target = CommandLimiter(slow).target(Command(0.5, 1.0))
    assert target.omega / target.v == pytest.approx(2.0)
    wheels = WheelMapper(slow).to_wheels(*target)
    assert max(abs(wheels.left), abs(wheels.right)) == pytest.approx(5.0)


def test_reversals_are_counted_and_a_deadband_is_not_one() -> None:
    limiter = CommandLimiter(dataclasses.replace(SPEC, a_max=100.0))
    for v in (0.3, 0.0, 0.3, -0.3, -0.3, 0.0005, -0.2, 0.2):
        limiter(Command(v, 0.0), DT)
    assert limiter.reversals == 2  # + to -, and - (past the near-zero 0.0005) to +
    limiter.reset()
    assert limiter.reversals == 0


def test_non_finite_request_passes_through_for_the_plant_to_report() -> None:
    applied = CommandLimiter(SPEC)(Command(math.nan, 0.0), DT)
    assert math.isnan(applied.v)


def test_kinematic_plant_drives_the_limited_command() -> None:
    scenario = scenario_from_mapping(
        {"name": "open", "start": {"x": 0, "y": 0, "theta": 0}, "goal": {"x": 9, "y": 0}}
    )
    plant = KinematicPlant()
    plant.reset(scenario)
    state = plant.step(Command(5.0, 0.0), 0.1)  # asks 5 m/s from rest
    # a_max = 1 m/s^2 lets 0.1 m/s through in 0.1 s: 0.01 m, not 0.5 m.
    assert state.x == pytest.approx(SPEC.a_max * 0.1 * 0.1)


def test_torque_envelope_follows_the_torque_speed_line() -> None:
    stall, no_load = SPEC.stall_torque, SPEC.no_load_speed
    assert torque_bound(10.0, 0.0, stall, no_load) == stall
    assert torque_bound(10.0, 0.5 * no_load, stall, no_load) == pytest.approx(0.5 * stall)
    assert torque_bound(10.0, 1.2 * no_load, stall, no_load) == 0.0
    assert torque_bound(-10.0, 0.5 * no_load, stall, no_load) == -stall  # braking
    assert torque_bound(0.1, 0.5 * no_load, stall, no_load) == 0.1


def test_drives_lag_the_torque_and_report_saturation() -> None:
    drives = WheelDrives(SPEC, 0.0005)
    first = list(drives.update((20.0, 20.0), (0.0, 0.0)))
    # One tick of a 2 ms lag passes about a fifth of the (saturated) stall torque.
    assert 0.0 < first[0] < 0.25 * SPEC.stall_torque
    for _ in range(40):
        torques = drives.update((20.0, 20.0), (0.0, 0.0))
    assert torques[0] == pytest.approx(SPEC.stall_torque, rel=1e-3)
    assert drives.saturated_fraction == 1.0
    drives.reset()
    for _ in range(40):
        drives.update((1.0, 1.0), (1.0, 1.0))
    assert drives.saturated_fraction == 0.0
    assert drives.torque == [0.0, 0.0]


def test_integral_stops_growing_while_saturated() -> None:
    drives = WheelDrives(SPEC, 0.0005)
    for _ in range(2000):
        drives.update((20.0, 20.0), (0.0, 0.0))
    assert drives.integral == [0.0, 0.0]
