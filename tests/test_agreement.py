"""The declared verdict on real runs: ideal and physics agree by default, and each part
can say no: slippery wheels (path), a heavy robot (timing), a bistable scene (tie)."""

from __future__ import annotations

from functools import cache

import pytest

from iapf.analysis.agreement import FRECHET_TOLERANCE_M, TOLERANCES, Judged, judge_agreement
from iapf.analysis.ties import Branches, moved_starts, tie_probe
from iapf.jobs.envelope_grid import vary
from iapf.sim.loop import RunResult, simulate
from iapf.sim.plant import KinematicPlant
from iapf.sim.registry import make_plant
from iapf.world.scenario import resolve_scenario

pytestmark = pytest.mark.physics
BulletPlant = pytest.importorskip("iapf.physics.bullet_plant").BulletPlant


@cache
def _pair(
    env: str = "EN1",
    planner: str = "iapf",
    axis: str = "default",
    value: float = 0.0,
    engine: str = "bullet",
) -> tuple[RunResult, RunResult]:
    scenario = vary(resolve_scenario(env), axis, value)
    ideal = simulate(scenario, planner, KinematicPlant())
    plant = make_plant(engine)
    try:
        return ideal, simulate(scenario, planner, plant)
    finally:
        plant.close()


def test_default_robot_agrees_with_the_ideal_run() -> None:
    verdict = judge_agreement(*_pair())
    assert verdict.agrees, verdict.reason
    assert verdict.reason == ""
    assert verdict.agreement == "agrees"
    assert verdict.frechet_m <= FRECHET_TOLERANCE_M


def test_slippery_wheels_are_reported_as_disagreeing() -> None:
    # Wheel friction 0.1 cannot carry the commanded launch and turns: the wheels slip
    # and the robot falls behind its twin (2.5 s late in EN1, on a path 0.07 m off).
    ideal, physics = _pair(axis="wheel_friction", value=0.1)
    verdict = judge_agreement(ideal, physics)
    assert verdict.disagrees
    assert "timing" in verdict.failed
    assert "time-aligned RMS" in verdict.reason
    assert "bullet: torque saturated" in verdict.reason
    assert "slip peak" in verdict.reason
    assert physics.extras["slip_peak_mps"] > _pair()[1].extras["slip_peak_mps"]


def test_a_different_outcome_disagrees_even_on_the_same_path() -> None:
    ideal, physics = _pair()
    stuck = type(physics)(**{**physics.__dict__, "reason": type(physics.reason).STUCK})
    verdict = judge_agreement(ideal, stuck)
    assert verdict.agreement == "outcome"
    assert "outcome kinematic reached vs bullet stuck" in verdict.reason


@pytest.mark.slow
def test_a_40_kg_robot_in_en3_disagrees_in_timing_with_its_motors_saturated() -> None:
    ideal, heavy = _pair("EN3", axis="payload_kg", value=40.0)
    verdict = judge_agreement(ideal, heavy)
    assert verdict.disagrees
    assert "timing" in verdict.failed
    # It lags its twin all the way (time-aligned RMS), arriving late.
    assert verdict.rms_m > TOLERANCES.rms_m
    assert verdict.time_delta_s > 0.5
    assert heavy.extras["torque_saturated_fraction"] > 0.05  # the motors are at their limit
    assert "torque saturated" in verdict.reason
    # Its timing part is what sees the lateness: the path alone is within 0.15 m.
    assert verdict.frechet_m < 0.15


@pytest.mark.slow
def test_a_10_mps2_limit_shows_its_wheel_slip() -> None:
    ideal, fast = _pair("EN3", axis="a_max_mps2", value=10.0)
    verdict = judge_agreement(ideal, fast)
    # The wheels spin at launch (0.25 m/s here; the reflected rotor inertia takes part
    # of the launch torque that spun them faster before it was counted).
    assert fast.extras["slip_peak_mps"] > 0.2
    assert _pair("EN3")[1].extras["slip_peak_mps"] < 0.1
    assert Judged.of_result(fast).extras["slip_peak_mps"] == fast.extras["slip_peak_mps"]
    assert verdict.rms_m > judge_agreement(*_pair("EN3")).rms_m


def _other_way(
    env: str, planner: str, engine: str, axis: str = "default", value: float = 0.0
) -> tuple[RunResult, Branches, RunResult]:
    """The ideal run, its tie probe, and a physics run from the moved start whose ideal
    run went the other way round (the engine, from 1 mm aside, passes on that side)."""
    scenario = vary(resolve_scenario(env), axis, value)
    ideal = simulate(scenario, planner, KinematicPlant())
    probe = tie_probe(scenario, planner, Judged.of_result(ideal))
    side = 0 if "moved 1 mm left" in probe.why else 1
    plant = make_plant(engine)
    try:
        physics = simulate(moved_starts(scenario)[side], planner, plant)
    finally:
        plant.close()
    return ideal, probe, physics


@pytest.mark.slow
def test_tapf_in_a_bistable_scene_is_a_tie_not_a_disagreement() -> None:
    pytest.importorskip("mujoco")
    # With the engines matched MuJoCo no longer breaks TAPF's EN5 tie the other way
    # from the same start (EN4 neither: it stalls on the ideal's side, its stuck path
    # 0.11 m off, a path disagreement); from the start 1 mm aside where the ideal goes
    # the other way, it does: metres from the ideal run, yet no plant to blame.
    ideal, probe, physics = _other_way("EN5", "tapf", "mujoco")
    assert "bistable" in probe.why
    assert judge_agreement(ideal, physics).disagrees
    verdict = judge_agreement(ideal, physics, probe=lambda: probe)
    assert verdict.tie, verdict.reason
    assert not verdict.disagrees
    assert verdict.reason.startswith("tie: the ideal run is bistable")


@pytest.mark.slow
def test_iapf_robust_in_en4_is_a_tie_and_iapf_in_en3_is_not_bistable() -> None:
    # At wheel friction 0.1 iapf-robust's ideal run of EN4 goes round the other side of
    # the obstacle from a start 1 mm to the left; so does Bullet from there.
    ideal, found, physics = _other_way("EN4", "iapf-robust", "bullet", "wheel_friction", 0.1)
    assert "bistable" in found.why
    assert "path shifts" in found.why
    assert len(found.runs) == 2  # the ideal and the one moved run that went the other way
    assert judge_agreement(ideal, physics).disagrees
    verdict = judge_agreement(ideal, physics, probe=lambda: found)
    assert verdict.tie, verdict.reason
    # The probe can say no: a scene with one way round is not a tie.
    ideal, _ = _pair("EN3")
    assert tie_probe(resolve_scenario("EN3"), "iapf", Judged.of_result(ideal)).runs == ()
