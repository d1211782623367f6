"""The wheel-speed mapper: (v, ω) <-> (ω_L, ω_R), saturation keeping the curvature."""

from __future__ import annotations

import math
import subprocess
import sys

import pytest
from hypothesis import given
from hypothesis import strategies as st

from iapf.sim.wheels import WheelMapper, turn_radius
from iapf.world.robot import RobotSpec, load_robot_spec

SPEC = load_robot_spec()
MAPPER = WheelMapper(SPEC)
speeds = st.floats(-3.0, 3.0, allow_nan=False)


def test_straight_line_drives_both_wheels_alike() -> None:
    wheels = MAPPER.to_wheels(0.4, 0.0)
    assert wheels.left == wheels.right == pytest.approx(0.4 / SPEC.wheel_radius)
    assert wheels.scale == 1.0


@pytest.mark.parametrize("omega", [1.0, -1.0])
def test_spin_in_place_turns_the_wheels_opposite(omega: float) -> None:
    wheels = MAPPER.to_wheels(0.0, omega)
    rim = omega * SPEC.track / 2
    assert wheels.left == pytest.approx(-rim / SPEC.wheel_radius)
    assert wheels.right == pytest.approx(rim / SPEC.wheel_radius)
    # Counter-clockwise (ω > 0) means the right wheel runs forward.
    assert math.copysign(1.0, wheels.right) == math.copysign(1.0, omega)
    v, w = MAPPER.to_body(wheels.left, wheels.right)
    assert v == pytest.approx(0.0, abs=1e-12)
    assert w == pytest.approx(omega)


def test_arc_radius_from_wheel_speeds() -> None:
    # An arc of radius R: the wheels run on radii R ∓ b/2, so ω_R/ω_L = (R + b/2)/(R − b/2).
    radius, v = 1.2, 0.3
    wheels = MAPPER.to_wheels(v, v / radius)
    b = SPEC.track
    assert wheels.right / wheels.left == pytest.approx((radius + b / 2) / (radius - b / 2))
    v_back, w_back = MAPPER.to_body(wheels.left, wheels.right)
    assert turn_radius(v_back, w_back) == pytest.approx(radius)


def test_turn_radius_limits() -> None:
    assert turn_radius(0.5, 0.0) == math.inf
    assert turn_radius(0.0, 1.0) == 0.0


@given(speeds, speeds)
def test_round_trip_below_the_limit(v: float, omega: float) -> None:
    wheels = MAPPER.to_wheels(v, omega)
    back_v, back_w = MAPPER.to_body(wheels.left, wheels.right)
    assert back_v == pytest.approx(v * wheels.scale, abs=1e-12)
    assert back_w == pytest.approx(omega * wheels.scale, abs=1e-12)


@given(st.floats(-50.0, 50.0), st.floats(-200.0, 200.0))
def test_saturation_keeps_curvature_and_the_limit(v: float, omega: float) -> None:
    wheels = MAPPER.to_wheels(v, omega)
    limit = SPEC.max_wheel_speed
    assert max(abs(wheels.left), abs(wheels.right)) <= limit * (1 + 1e-12)
    assert 0.0 < wheels.scale <= 1.0
    raw_left = (v - omega * SPEC.track / 2) / SPEC.wheel_radius
    raw_right = (v + omega * SPEC.track / 2) / SPEC.wheel_radius
    if max(abs(raw_left), abs(raw_right)) > limit:
        assert max(abs(wheels.left), abs(wheels.right)) == pytest.approx(limit)
    # Both wheels scaled alike: the commanded ω/v (the path's curvature) is kept.
    back_v, back_w = MAPPER.to_body(wheels.left, wheels.right)
    assert back_v == pytest.approx(v * wheels.scale, abs=1e-9)
    assert back_w == pytest.approx(omega * wheels.scale, abs=1e-9)


def test_saturated_spin_and_straight() -> None:
    fast = WheelMapper(RobotSpec(max_wheel_speed=5.0))
    straight = fast.to_wheels(10.0, 0.0)
    assert straight.left == straight.right == pytest.approx(5.0)
    spin = fast.to_wheels(0.0, -100.0)
    assert spin.left == pytest.approx(5.0)
    assert spin.right == pytest.approx(-5.0)


def test_mapper_and_urdf_modules_do_not_import_pybullet() -> None:
    code = (
        "import sys, iapf.physics, iapf.sim.wheels, iapf.physics.urdf, iapf.physics.frames;"
        "import iapf.core.planners, iapf.core.control, iapf.sim.metrics, iapf.sim.loop;"
        "import iapf.analysis.deviation;"
        "sys.exit(1 if 'pybullet' in sys.modules else 0)"
    )
    assert subprocess.run([sys.executable, "-c", code], check=False).returncode == 0
