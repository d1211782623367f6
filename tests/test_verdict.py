"""The three-part verdict on synthetic runs: each part can say no, ties are kept apart."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st

from iapf.analysis.agreement import (
    TOLERANCES,
    AgreementError,
    Branches,
    Judged,
    Tolerances,
    judge,
    judge_paths,
    loads,
    stress_note,
)


def _run(plant: str, speed: float, *, reason: str = "reached", shift: float = 0.0) -> Judged:
    """A straight 10 m run at ``speed`` [m/s], sampled every 0.1 s, ``shift`` [m] sideways."""
    duration = 10.0 / speed
    t = np.arange(0.0, duration + 1e-9, 0.1)
    xy = np.stack([speed * t, np.full_like(t, shift)], axis=-1)
    ttg = float(t[-1]) if reason == "reached" else math.nan
    extras = (
        {} if plant == "kinematic" else {"torque_saturated_fraction": 0.12, "slip_peak_mps": 0.4}
    )
    return Judged(plant, reason, ttg, t, xy, extras)


def test_the_same_run_agrees() -> None:
    verdict = judge(_run("kinematic", 0.3), _run("bullet", 0.3))
    assert verdict.agrees
    assert verdict.agreement == "agrees"
    assert verdict.reason == ""
    assert verdict.frechet_m == 0.0
    assert verdict.rms_m == 0.0
    assert verdict.time_delta_s == 0.0


def test_a_late_robot_on_the_same_path_fails_timing_only() -> None:
    # 11 % slower on exactly the ideal path: Fréchet cannot see it, timing does.
    ideal, late = _run("kinematic", 0.3), _run("bullet", 0.27)
    verdict = judge(ideal, late)
    assert not verdict.agrees
    assert verdict.disagrees
    assert verdict.agreement == "timing"
    assert verdict.failed == ("timing",)
    assert verdict.frechet_m < 0.02  # the same line, sampled at other instants
    assert "time to goal" in verdict.reason
    assert "time-aligned RMS" in verdict.reason
    # The physics figures that explain it travel with the verdict.
    assert "bullet: torque saturated 12.0% of ticks, slip peak 0.40 m/s" in verdict.reason
    # Without its timing part the verdict would call this run agreeing.
    assert judge(ideal, late, tolerances=TOLERANCES.without_timing()).agrees


def test_each_part_is_named_when_it_fails() -> None:
    ideal = _run("kinematic", 0.3)
    assert judge(ideal, _run("bullet", 0.3, shift=0.2)).agreement == "path"
    assert judge(ideal, _run("bullet", 0.3, shift=1.0)).agreement == "path+timing"
    stuck = judge(ideal, _run("bullet", 0.3, reason="stuck"))
    assert stuck.agreement == "outcome"
    assert "outcome kinematic reached vs bullet stuck" in stuck.reason


def test_a_small_time_difference_is_allowed() -> None:
    # 2 % late on a 33 s run: inside both the 5 % and the 1 s floor... and the RMS.
    verdict = judge(_run("kinematic", 0.3), _run("bullet", 0.294))
    assert verdict.agrees, verdict.reason


def test_a_tie_is_reported_apart_and_probed_only_on_disagreement() -> None:
    ideal = _run("kinematic", 0.3)
    other_way = _run("kinematic", 0.3, shift=1.0)  # the ideal, moved 1 mm, goes round there
    calls: list[int] = []

    def probe() -> Branches:
        calls.append(1)
        return Branches((ideal, other_way), "the ideal run is bistable (moved 1 mm left ...)")

    assert judge(ideal, _run("bullet", 0.3), probe=probe).agrees
    assert calls == []  # an agreeing pair costs no probe
    tie = judge(ideal, _run("bullet", 0.3, shift=1.0), probe=probe)
    assert calls == [1]
    assert tie.tie
    assert not tie.agrees
    assert not tie.disagrees
    assert tie.agreement == "tie"
    assert tie.failed == ()
    assert tie.reason.startswith("tie: the ideal run is bistable")
    # Following neither way of the ideal is still a disagreement, bistable or not.
    astray = judge(ideal, _run("bullet", 0.3, shift=0.5), probe=probe)
    assert astray.disagrees
    assert "do not follow two of its ways" in astray.reason
    assert "bullet follows none, nearest" in astray.reason
    # Two runs near the same way, yet apart from each other, are not a tie either.
    above, below = _run("bullet", 0.3, shift=0.06), _run("mujoco", 0.3, shift=-0.06)
    assert judge(above, below, probe=probe).agreement == "path"
    # A probe that finds the ideal steady leaves the disagreement standing.
    steady = judge(ideal, _run("bullet", 0.3, shift=1.0), probe=Branches)
    assert steady.disagrees
    assert steady.agreement == "path+timing"


def test_the_columns_every_job_writes() -> None:
    verdict = judge(_run("kinematic", 0.3), _run("bullet", 0.27))
    assert verdict.columns() == {
        "agrees": False,
        "agreement": "timing",
        "agreement_why": verdict.reason,
    }


def test_a_measured_deviation_is_used_without_samples() -> None:
    a = Judged("kinematic", "reached", 30.0)
    b = Judged("bullet", "reached", 30.2)
    assert judge(a, b, deviation=(0.02, 0.05)).agrees
    assert judge(a, b, deviation=(0.02, 0.5)).agreement == "timing"
    with pytest.raises(ValueError, match="samples"):
        judge(a, b)


@pytest.mark.parametrize("field", ["frechet_m", "rms_m", "time_to_goal_fraction", "time_to_goal_s"])
@pytest.mark.parametrize("bad", [0.0, -1.0, math.nan])
def test_tolerances_must_be_positive(field: str, bad: float) -> None:
    with pytest.raises(AgreementError, match=field):
        Tolerances(**{field: bad})


def test_paths_without_times_are_judged_by_shape() -> None:
    line, up = np.array([[0.0, 0.0], [1.0, 0.0]]), np.array([0.0, 1.0])
    assert judge_paths(("a", "reached", line), ("b", "reached", line + 0.05 * up)).agrees
    far = judge_paths(("a", "reached", line), ("b", "reached", line + 0.5 * up))
    assert far.agreement == "path"


@given(st.floats(5.0, 200.0), st.floats(-0.5, 0.5))
def test_timing_is_symmetric_in_early_and_late(ideal_s: float, fraction: float) -> None:
    # Early and late by the same time are judged alike, against the stated allowance.
    allowed = TOLERANCES.time_allowed_s(ideal_s)
    assume(abs(abs(fraction) * ideal_s - allowed) > 1e-6)  # not on the boundary's round-off
    ideal = Judged("kinematic", "reached", ideal_s)
    early = judge(ideal, Judged("bullet", "reached", ideal_s * (1 - fraction)), deviation=(0, 0))
    late = judge(ideal, Judged("bullet", "reached", ideal_s * (1 + fraction)), deviation=(0, 0))
    assert early.agrees == late.agrees
    assert late.agrees == (abs(fraction) * ideal_s <= allowed)


def test_a_report_says_when_the_scenes_do_not_stress_the_robot() -> None:
    quiet = {"torque_saturated_fraction": 0.0, "slip_peak_mps": 0.03}
    note = stress_note([quiet, quiet])
    assert note.startswith("These scenes do not stress the robot")
    assert "at most 0.0% of ticks" in note
    assert loads(quiet) == ()
    # One run that loads its motors, or its tyres, and the note is not said.
    assert loads({"torque_saturated_fraction": 0.12}) == ("motors",)
    assert loads({"slip_peak_mps": 0.45}) == ("traction",)
    assert stress_note([quiet, {"torque_saturated_fraction": 0.12}]) == ""
    assert stress_note([quiet, {"slip_peak_mps": 0.45}]) == ""
    assert stress_note([]) == ""  # no physics run: nothing to say
