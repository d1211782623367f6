"""The validation envelope: it runs through the batch store, and it can say "no"."""

from __future__ import annotations

import csv
import dataclasses
import itertools
import math
from pathlib import Path

import pytest

from iapf.analysis.agreement import EnvelopeCell
from iapf.jobs import envelope
from iapf.jobs.envelope import EnvelopeError, run_envelope, settings, vary
from iapf.world.scenario import resolve_scenario

pytestmark = [pytest.mark.physics, pytest.mark.mujoco]
pytest.importorskip("pybullet")
pytest.importorskip("mujoco")


def test_axes_move_the_setting_they_name() -> None:
    base = resolve_scenario("EN1")
    assert vary(base, "wheel_friction", 0.3).physics.wheel_friction == 0.3
    assert vary(base, "payload_kg", 5.0).robot.body_mass == base.robot.body_mass + 5.0
    fast = vary(base, "a_max_mps2", 2.0 * base.robot.a_max)
    assert fast.robot.alpha_max == pytest.approx(2.0 * base.robot.alpha_max)
    assert vary(base, "sensing_latency_s", 0.3).physics.sensing_latency == 0.3
    assert vary(base, "stall_torque_nm", 0.3).robot.stall_torque == 0.3
    assert vary(base, "default", 0.0) == base


def test_unknown_axis_is_refused_by_name() -> None:
    with pytest.raises(EnvelopeError, match="'grip'"):
        settings(["grip"])


def _one_setting(
    out: Path, monkeypatch: pytest.MonkeyPatch, axis: str, value: float
) -> tuple[list[EnvelopeCell], dict[str, Path], dict[tuple[str, str], EnvelopeCell]]:
    """The envelope of IAPF in EN1 at the default and at ``axis = value``: its cells,
    its files, and the ideal pairs by (axis, engine)."""
    monkeypatch.setitem(envelope.AXES, axis, (value,))
    cells, files = run_envelope(out, envs=["EN1"], planners=["iapf"], axes=[axis], workers=0)
    ideal = {(c.axis, c.other): c for c in cells if c.reference == "kinematic"}
    return cells, files, ideal


def test_slippery_wheels_break_the_envelope_and_the_default_holds(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    cells, files, ideal = _one_setting(tmp_path, monkeypatch, "wheel_friction", 0.1)
    assert ideal[("default", "bullet")].agrees
    assert ideal[("default", "mujoco")].agrees
    for engine in ("bullet", "mujoco"):
        slippery = ideal[("wheel_friction", engine)]
        assert not slippery.agrees
        # The wheels slip and the robot falls behind its twin.
        assert "timing" in slippery.agreement.split("+")
        assert "time-aligned RMS" in slippery.why
    with files["csv"].open(encoding="utf-8") as handle:
        rows = list(csv.DictReader(handle))
    assert len(rows) == len(cells) == 2 * 3  # two settings, three pairs
    verdict = files["verdict"].read_text(encoding="utf-8")
    assert "iapf EN1, wheel_friction = 0.1, bullet: timing" in verdict
    assert files["heatmap_iapf"].stat().st_size > 0
    # A second call resumes from the store: nothing is run again, same verdict.
    again, _ = run_envelope(
        tmp_path, envs=["EN1"], planners=["iapf"], axes=["wheel_friction"], workers=0
    )
    assert again == cells


def test_cli_refuses_an_unknown_axis_with_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from iapf.cli import main

    assert main(["envelope", "--out", str(tmp_path), "--axes", "grip"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1
    assert "grip" in err[0]


@pytest.mark.slow
def test_weak_motors_saturate_and_the_verdict_blames_them_in_timing(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    # 0.1 N·m of stall torque is less than the 1 m/s² limit asks of a wheel and its
    # reflected rotor: the motors saturate and the robot falls so far behind its twin
    # that, in both engines, it ends stuck.
    _, files, ideal = _one_setting(tmp_path, monkeypatch, "stall_torque_nm", 0.1)
    for engine in ("bullet", "mujoco"):
        default, weak = ideal[("default", engine)], ideal[("stall_torque_nm", engine)]
        assert default.agrees
        assert default.torque_saturated_fraction < 0.01
        assert weak.torque_saturated_fraction > 0.1
        assert "timing" in weak.agreement.split("+"), weak.why
        assert "torque saturated" in weak.why
    verdict = files["verdict"].read_text(encoding="utf-8")
    causes = verdict.split("## Where motors, traction and contact change the result")[1]
    line = next(x for x in causes.splitlines() if x.startswith("- iapf, stall_torque_nm"))
    assert line.startswith("- iapf, stall_torque_nm = 0.1: motors (2 pairs; failed ")
    assert "timing" in line
    assert "- iapf, default" not in causes  # at the default nothing changes the result
    # ...and the page says the scene at the default does not load the motors or tyres.
    assert "At the default setting: these scenes do not stress the robot" in causes


def _speed_step(scenario: object, v: float = 0.02, steps: int = 15) -> list[float]:
    """The robot's speed [m/s] each 10 ms control step after a small step of the speed
    command ``v`` [m/s] (small enough that no motor saturates), in MuJoCo."""
    from iapf.core.control import Command
    from iapf.sim.registry import make_plant

    plant = make_plant("mujoco")
    try:
        xs = [plant.reset(scenario).x]  # type: ignore[arg-type]
        xs += [plant.step(Command(v, 0.0), 0.01).x for _ in range(steps)]
    finally:
        plant.close()
    return [(b - a) / 0.01 for a, b in itertools.pairwise(xs)]


def _rise_time(speeds: list[float], level: float) -> float:
    """When [s] the speed first reaches ``level``, interpolated between samples."""
    for k, (a, b) in enumerate(zip([0.0, *speeds], speeds, strict=False)):
        if b >= level:
            return 0.01 * (k + (level - a) / (b - a))
    return math.inf


def test_a_payload_retune_keeps_the_speed_loop_as_fast_as_the_bare_robot() -> None:
    # The driver is retuned for the load from the inertia the engines simulate, the
    # rotors reflected through the gearboxes included: the loaded robot answers a
    # small speed step as fast as the bare one. Gains scaled by the mass alone (the
    # rotors left out) make the loop faster; gains left as they are, much slower.
    base = resolve_scenario("EN1")
    level = 0.63 * 0.02
    bare = _rise_time(_speed_step(base), level)
    loaded = vary(base, "payload_kg", 40.0)
    assert loaded.robot.body_mass == base.robot.body_mass + 40.0
    assert _rise_time(_speed_step(loaded), level) == pytest.approx(bare, rel=0.15)
    robot = base.robot
    mass = robot.body_mass + 2.0 * robot.wheel_mass
    by_mass = dataclasses.replace(
        loaded.robot,
        driver_kp=robot.driver_kp * (mass + 40.0) / mass,
        driver_ki=robot.driver_ki * (mass + 40.0) / mass,
    )
    by_mass_rise = _rise_time(_speed_step(base.model_copy(update={"robot": by_mass})), level)
    assert by_mass_rise < 0.8 * bare
    untuned = dataclasses.replace(
        loaded.robot, driver_kp=robot.driver_kp, driver_ki=robot.driver_ki
    )
    assert _rise_time(_speed_step(base.model_copy(update={"robot": untuned})), level) > 2 * bare
