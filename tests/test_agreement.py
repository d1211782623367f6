"""The declared verdict on real runs: ideal and physics agree by default, and each part
can say no: slippery wheels (path), a heavy robot (timing), a bistable scene (tie); the
tie probe says no where a scene has one way."""

from __future__ import annotations

import dataclasses
from functools import cache

import pytest

from iapf.analysis.agreement import (
    FRECHET_TOLERANCE_M,
    TOLERANCES,
    Agreement,
    Judged,
    judge_agreement,
)
from iapf.analysis.deviation import discrete_frechet
from iapf.analysis.ties import Branches, tie_probe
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
    stuck = dataclasses.replace(physics, record=dataclasses.replace(physics.record, reason="stuck"))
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


def _judged_with_probe(
    env: str, planner: str, engine: str, axis: str = "default", value: float = 0.0
) -> tuple[RunResult, RunResult, Branches, Agreement]:
    """The scene's own ideal and physics runs (no start moved), the ideal's tie probe,
    and the verdict with that probe."""
    ideal, physics = _pair(env, planner, axis, value, engine)
    scenario = vary(resolve_scenario(env), axis, value)
    probe = tie_probe(scenario, planner, Judged.of_result(ideal))
    return ideal, physics, probe, judge_agreement(ideal, physics, probe=lambda: probe)


def _side(run: RunResult) -> str:
    """Which side of the start-goal line y = 5 the run passes the obstacle on."""
    y = run.trajectory.xy[:, 1]
    return "above" if y.max() - 5.0 > 5.0 - y.min() else "below"


@pytest.mark.slow
def test_tapf_in_en5_ties_where_mujoco_takes_the_other_side_and_agrees_at_the_defaults() -> None:
    pytest.importorskip("mujoco")
    # EN5's obstacle sits on the start-goal line. The ideal passes below; moved 1 mm
    # left or turned 1 mrad left, it passes above. At the defaults both engines pass
    # below and agree; at wheel friction 0.3 MuJoCo, from the scene's own start,
    # passes above, metres from the ideal run: the ideal's other way, a tie.
    for engine in ("bullet", "mujoco"):
        assert judge_agreement(*_pair("EN5", "tapf", engine=engine)).agrees
    ideal, physics, probe, verdict = _judged_with_probe(
        "EN5", "tapf", "mujoco", "wheel_friction", 0.3
    )
    assert (_side(ideal), _side(physics)) == ("below", "above")
    assert "moved 1 mm left its path shifts" in probe.why
    assert "turned 1 mrad left its path shifts" in probe.why
    assert judge_agreement(ideal, physics).disagrees  # without the probe
    assert verdict.tie, verdict.reason
    assert not verdict.disagrees
    assert verdict.frechet_m > 3.0


@pytest.mark.slow
def test_tapf_in_en4_is_bistable_but_its_engines_disagree_in_the_stall_not_in_the_side() -> None:
    # EN4 is bistable for TAPF (1 mm or 1 mrad to the left, the ideal passes above), yet
    # both engines pass below with the ideal and stall with it at the same local
    # minimum 0.5 m past the goal, where the obstacle's repulsion holds the robot. Their
    # paths part only there: each robot wanders along the minimum's valley until the
    # run is declared stuck, and the wanders differ by more than the path tolerance.
    # Not a tie: no plant took the ideal's other way.
    pytest.importorskip("mujoco")
    for engine in ("bullet", "mujoco"):
        ideal, physics, probe, verdict = _judged_with_probe("EN4", "tapf", engine)
        assert "bistable" in probe.why
        assert ideal.reason.value == physics.reason.value == "stuck"
        assert _side(ideal) == _side(physics) == "below"
        assert verdict.agreement == "path", verdict.reason
        assert f"{engine} follows none, nearest the unmoved ideal's way" in verdict.reason
        # Up to the stall (the robot past x = 10.3 m) the paths agree closely.
        cut = [r.trajectory.xy[r.trajectory.xy[:, 0] < 10.3] for r in (ideal, physics)]
        assert discrete_frechet(*cut) < 0.5 * FRECHET_TOLERANCE_M
        assert verdict.frechet_m > FRECHET_TOLERANCE_M
    # At wheel friction 0.3 MuJoCo does pass above, the ideal's other way, but its
    # wander in the stall leaves that way too: still a disagreement, said as such.
    ideal, physics, probe, verdict = _judged_with_probe(
        "EN4", "tapf", "mujoco", "wheel_friction", 0.3
    )
    assert (_side(ideal), _side(physics)) == ("below", "above")
    assert verdict.disagrees, verdict.reason
    assert "mujoco follows none, nearest a moved ideal's way" in verdict.reason


@pytest.mark.slow
def test_iapf_robust_in_en4_is_bistable_and_its_engines_keep_the_ideals_side() -> None:
    # EN4 is bistable for iapf-robust too (1 mm or 1 mrad to the left, the ideal passes
    # above, 2.4 m away); from the scene's own start both engines pass below with the
    # ideal and agree with it, at the defaults and at wheel friction 0.1.
    pytest.importorskip("mujoco")
    ideal = _pair("EN4", "iapf-robust")[0]
    probe = tie_probe(resolve_scenario("EN4"), "iapf-robust", Judged.of_result(ideal))
    assert "moved 1 mm left its path shifts 2.4" in probe.why
    for axis, value in (("default", 0.0), ("wheel_friction", 0.1)):
        for engine in ("bullet", "mujoco"):
            ideal, physics = _pair("EN4", "iapf-robust", axis, value, engine)
            assert _side(ideal) == _side(physics) == "below"
            assert judge_agreement(ideal, physics).agrees


@pytest.mark.slow
def test_the_probe_finds_no_tie_where_the_scene_has_one_way() -> None:
    # IAPF in EN3 and EN1 goes the same way from all four nearby starts; a real
    # disagreement there (wheel friction 0.1) stays one with the probe.
    for env in ("EN3", "EN1"):
        ideal, _ = _pair(env)
        assert tie_probe(resolve_scenario(env), "iapf", Judged.of_result(ideal)).runs == ()
    _, _, probe, verdict = _judged_with_probe("EN1", "iapf", "bullet", "wheel_friction", 0.1)
    assert probe.runs == ()
    assert verdict.disagrees
    assert "timing" in verdict.failed
