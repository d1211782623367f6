"""The URDF is rendered from the one spec, and PyBullet measures the spec's dimensions."""

from __future__ import annotations

import dataclasses
import re
from pathlib import Path

import pytest

from iapf.physics.urdf import committed_urdf_path, render_urdf
from iapf.world.assets import sim_assets_dir
from iapf.world.robot import RobotSpec, load_robot_spec, robot_names

SPEC = load_robot_spec()


@pytest.mark.parametrize("name", robot_names())
def test_committed_urdf_equals_the_rendered_spec(name: str) -> None:
    spec = load_robot_spec(name)
    committed = committed_urdf_path(spec).read_text(encoding="utf-8")
    assert committed == render_urdf(spec), f"run iapf.physics.urdf.write_urdf({name!r} spec)"


def test_rendering_is_deterministic_and_follows_the_spec() -> None:
    assert render_urdf(SPEC) == render_urdf(load_robot_spec())
    wider = dataclasses.replace(SPEC, track=0.32)
    assert 'xyz="0 0.16 0"' in render_urdf(wider)


def _unsourced(text: str) -> list[str]:
    """Field lines of a spec file whose comment carries no [TAG] defined in its header."""
    lines = text.splitlines()
    header = " ".join(line for line in lines if line.startswith("#"))
    bad = []
    for line in lines:
        if not line or line.startswith(("#", "name:")):
            continue
        tags = re.findall(r"\[([A-Z0-9]+)\]", line.partition("#")[2])
        if not tags or not all(f"[{tag}]" in header for tag in tags):
            bad.append(line)
    return bad


@pytest.mark.parametrize("name", robot_names())
def test_every_spec_value_names_its_source(name: str) -> None:
    text = (sim_assets_dir() / f"{name}.yaml").read_text(encoding="utf-8")
    fields = [x for x in text.splitlines() if x and not x.startswith(("#", "name:"))]
    assert len(fields) == len(dataclasses.fields(RobotSpec)) - 1  # one line per field
    assert _unsourced(text) == []


def test_the_source_check_rejects_unsourced_and_undefined_tags() -> None:
    text = (sim_assets_dir() / "diffbot.yaml").read_text(encoding="utf-8")
    bare = re.sub(r"(?m)^(stall_torque: *[0-9.]+).*$", r"\1", text)
    unknown = text.replace("# m/s      [IAPF]", "# m/s      [NOPE]", 1)
    assert [x.split(":")[0] for x in _unsourced(bare)] == ["stall_torque"]
    assert [x.split(":")[0] for x in _unsourced(unknown)] == ["v_max"]


@pytest.mark.physics
@pytest.mark.parametrize("name", robot_names())
def test_pybullet_measures_the_spec_dimensions(name: str) -> None:
    from iapf.physics.inspect import measure_robot

    spec = load_robot_spec(name)
    measured = measure_robot(committed_urdf_path(spec))
    assert measured.wheel_radius == pytest.approx(spec.wheel_radius, abs=1e-6)
    assert measured.wheel_width == pytest.approx(spec.wheel_width, abs=1e-6)
    assert measured.track == pytest.approx(spec.track, abs=1e-6)
    assert measured.footprint_radius == pytest.approx(spec.footprint_radius, abs=1e-4)
    # Standing on its wheels: axle at wheel-radius height, level.
    assert measured.axle_height == pytest.approx(spec.wheel_radius, abs=1e-3)
    assert measured.tilt < 1e-3
    assert measured.joints["left_wheel_joint"] == measured.joints["right_wheel_joint"] == 0
    if spec.drive == "skid":  # four driven wheels, no casters
        assert measured.joints["rear_left_wheel_joint"] == 0
        assert measured.joints["rear_right_wheel_joint"] == 0
        assert not any("caster" in name for name in measured.joints)
    else:
        assert measured.joints["rear_caster_joint"] == measured.joints["front_caster_joint"] == 4


@pytest.mark.physics
def test_a_modified_spec_is_measured_too(tmp_path: Path) -> None:
    from iapf.physics.inspect import measure_robot

    spec = dataclasses.replace(SPEC, wheel_radius=0.07, track=0.36, footprint_radius=0.25)
    path = tmp_path / "big.urdf"
    path.write_text(render_urdf(spec), encoding="utf-8")
    measured = measure_robot(path)
    assert measured.wheel_radius == pytest.approx(0.07, abs=1e-6)
    assert measured.track == pytest.approx(0.36, abs=1e-6)
    assert measured.footprint_radius == pytest.approx(0.25, abs=1e-4)
    assert measured.axle_height == pytest.approx(0.07, abs=1e-3)
