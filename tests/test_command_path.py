"""One command path: the polar law, the limits and the unicycle step, written once on the
numerics ops, give the same floats for one robot and for an array of robots."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from iapf.core.control import Command, ControllerParams, polar_law
from iapf.core.kinematics import unicycle_step
from iapf.core.numerics import ARRAY, SCALAR
from iapf.sim.limits import CommandLimiter, CommandLimits
from iapf.world.robot import load_robot_spec, robot_names

coord = st.floats(-20.0, 20.0, allow_nan=False)
angle = st.floats(-10.0, 10.0, allow_nan=False)
force = st.floats(-1e3, 1e3, allow_nan=False)
speed = st.floats(-3.0, 3.0, allow_nan=False, allow_subnormal=False)
turn = st.floats(-10.0, 10.0, allow_nan=False, allow_subnormal=False)
N = 64


def _rows(draw: st.DrawFn, element: st.SearchStrategy[float]) -> np.ndarray:
    return np.array(draw(st.lists(element, min_size=N, max_size=N)))


@st.composite
def states(draw: st.DrawFn) -> dict[str, np.ndarray]:
    keys = {"x": coord, "y": coord, "theta": angle, "fx": force, "fy": force, "gx": coord}
    rows = {k: _rows(draw, v) for k, v in keys.items()}
    rows["gy"] = _rows(draw, coord)
    rows["fx"][:4] = 0.0  # a field that vanishes
    rows["fy"][:4] = 0.0
    rows["gx"][4:8] = rows["x"][4:8]  # robots on their goal
    rows["gy"][4:8] = rows["y"][4:8]
    return rows


@pytest.mark.parametrize("law", ["smooth", "paper"])
@given(s=states())
@settings(max_examples=40, deadline=None)
def test_the_polar_law_gives_one_robot_and_a_batch_the_same_floats(
    law: str, s: dict[str, np.ndarray]
) -> None:
    ctrl = ControllerParams(law=law)
    goal = (s["gx"], s["gy"])
    v, w = polar_law(s["x"], s["y"], s["theta"], s["fx"], s["fy"], goal, ctrl, ARRAY)
    for i in range(N):
        one = polar_law(
            *(float(s[k][i]) for k in ("x", "y", "theta", "fx", "fy")),
            (float(s["gx"][i]), float(s["gy"][i])),
            ctrl,
            SCALAR,
        )
        assert one == (v[i], w[i]), i


@pytest.mark.parametrize("robot", robot_names())
@given(
    req=st.lists(st.tuples(speed, turn, speed, turn), min_size=N, max_size=N),
    dt=st.sampled_from([0.001, 0.01, 0.05, 0.5]),
)
@settings(max_examples=40, deadline=None)
def test_the_limits_give_one_robot_and_a_batch_the_same_floats(
    robot: str, req: list[tuple[float, float, float, float]], dt: float
) -> None:
    spec = load_robot_spec(robot)
    v, w, last_v, last_w = (np.array(c) for c in zip(*req, strict=True))
    av, aw = CommandLimits(spec).apply(v, w, last_v, last_w, dt, ARRAY)
    limiter = CommandLimiter(spec)
    for i in range(N):
        limiter.reset(Command(float(last_v[i]), float(last_w[i])))
        one = limiter(Command(float(v[i]), float(w[i])), dt)
        assert (one.v, one.omega) == (av[i], aw[i]), (robot, i)


def test_the_batch_limits_use_the_skid_base_s_effective_track() -> None:
    """A turn the Jackal's geometric track would allow, its effective track does not."""
    spec = load_robot_spec("jackal")
    v, omega = 1.5, 2.0
    geometric = (v + omega * 0.5 * spec.track) / spec.wheel_radius
    effective = (v + omega * 0.5 * spec.track * spec.track_multiplier) / spec.wheel_radius
    assert geometric < spec.max_wheel_speed < effective
    av, aw = CommandLimits(spec).target(np.array([v]), np.array([omega]), ARRAY)
    assert av[0] < v  # the wheels' limit binds, the curvature kept
    assert aw[0] < omega
    assert av[0] / aw[0] == pytest.approx(v / omega)
    one = CommandLimiter(spec).target(Command(v, omega))
    assert (one.v, one.omega) == (av[0], aw[0])


@given(
    s=st.lists(st.tuples(coord, coord, angle, speed, turn), min_size=N, max_size=N),
    dt=st.sampled_from([0.001, 0.01, 0.05]),
)
@settings(max_examples=40, deadline=None)
def test_the_unicycle_step_gives_one_robot_and_a_batch_the_same_floats(
    s: list[tuple[float, float, float, float, float]], dt: float
) -> None:
    x, y, theta, v, w = (np.array(c) for c in zip(*s, strict=True))
    w[:4] = 0.0  # straight lines
    w[4:8] = 1e-9  # and nearly so, where sinc switches to its series
    ax, ay, at = unicycle_step(x, y, theta, v, w, dt, ARRAY)
    for i in range(N):
        one = unicycle_step(*(float(c[i]) for c in (x, y, theta, v, w)), dt, SCALAR)
        assert one == (ax[i], ay[i], at[i]), i
        assert -math.pi <= one[2] < math.pi
