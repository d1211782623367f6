"""The validation envelope: it runs through the batch store, and it can say "no"."""

from __future__ import annotations

import csv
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
    # reflected rotor: the motors saturate and the robot falls behind its twin (in
    # Bullet it falls so far behind that it ends stuck).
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
