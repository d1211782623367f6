"""The challenge's score and outcome, against hand-computed cases."""

from __future__ import annotations

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from iapf.analysis.barn_score import barn_score, judge_barn_run

# L = 13.59 m (world 0): T = 6.795 s, 2T = 13.59 s, 8T = 54.36 s.
L0 = 13.59


@pytest.mark.parametrize(
    ("time_s", "expected"),
    [
        (5.0, 0.5),  # faster than 2T: clipped up to 2T, 6.795 / 13.59
        (13.59, 0.5),  # exactly 2T
        (20.0, 6.795 / 20.0),  # inside: 0.33975
        (54.36, 0.125),  # exactly 8T
        (99.0, 0.125),  # slower than 8T: clipped down to 8T
    ],
)
def test_score_by_hand(time_s: float, expected: float) -> None:
    assert barn_score(True, time_s, L0) == pytest.approx(expected, rel=1e-12)


def test_failure_scores_zero_whatever_its_time() -> None:
    assert barn_score(False, 20.0, L0) == 0.0
    assert barn_score(False, math.nan, L0) == 0.0


def test_bad_inputs_are_refused() -> None:
    with pytest.raises(ValueError, match="optimal path length"):
        barn_score(True, 20.0, 0.0)
    with pytest.raises(ValueError, match="finite time"):
        barn_score(True, math.nan, L0)


@given(
    st.floats(0.0, 1e4, allow_nan=False),
    st.floats(0.1, 1e3, allow_nan=False),
)
def test_score_lies_between_an_eighth_and_a_half(time_s: float, length: float) -> None:
    score = barn_score(True, time_s, length)
    assert 0.125 - 1e-12 <= score <= 0.5 + 1e-12


def _judge(reason: str, **kw: float | bool) -> tuple[str, bool, float, float]:
    args: dict[str, float | bool] = {
        "final_distance_m": 0.8,
        "collided": False,
        "time_to_goal_s": 20.0,
        "end_time_s": 20.0,
        "optimal_length_m": L0,
    } | kw
    j = judge_barn_run(reason, **args)  # type: ignore[arg-type]
    return j.outcome, j.success, j.time_s, j.score


def test_reached_is_a_success_with_its_score() -> None:
    assert _judge("reached") == ("success", True, 20.0, pytest.approx(0.33975))


def test_reached_but_too_far_or_touching_is_not_a_success() -> None:
    assert _judge("reached", final_distance_m=1.2)[:2] == ("timeout", False)
    assert _judge("reached", collided=True)[:2] == ("collision", False)
    assert _judge("reached", collided=True)[3] == 0.0


def test_failures_are_the_challenge_outcomes() -> None:
    nan = math.nan
    collision = _judge("collision", collided=True, time_to_goal_s=nan, end_time_s=7.0)
    assert collision == ("collision", False, 7.0, 0.0)
    assert _judge("timeout", time_to_goal_s=nan, end_time_s=100.0)[:3] == (
        "timeout",
        False,
        100.0,
    )
    assert _judge("stuck", time_to_goal_s=nan, end_time_s=31.0)[:2] == ("timeout", False)
    assert _judge("fault", time_to_goal_s=nan, end_time_s=3.0)[:2] == ("fault", False)


def test_a_reach_after_the_limit_is_not_a_success() -> None:
    assert _judge("reached", time_to_goal_s=100.5, end_time_s=100.5)[:2] == ("timeout", False)
