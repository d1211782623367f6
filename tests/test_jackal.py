"""The Jackal's spec: a four-wheel skid-steer base with a box footprint, validated."""

from __future__ import annotations

import dataclasses
from typing import Any

import pytest
import yaml

from iapf.core.errors import InputFileError
from iapf.world.assets import sim_assets_dir
from iapf.world.robot import RobotSpec, load_robot_file, load_robot_spec
from iapf.world.yamlio import load_yaml_mapping

JACKAL = load_robot_spec("jackal")


def test_the_jackal_is_a_skid_steer_box_with_its_published_figures() -> None:
    assert JACKAL.drive == "skid"
    assert (JACKAL.footprint_length, JACKAL.footprint_width) == (0.508, 0.430)
    assert JACKAL.v_max == 2.0
    assert [name for name, _, _ in JACKAL.wheel_offsets] == [
        "left",
        "right",
        "rear_left",
        "rear_right",
    ]
    box = JACKAL.footprint
    assert box.is_box
    assert box.inscribed == pytest.approx(0.215)
    # The bounding circle bounds the box, and no more than rounding allows.
    assert 0.0 <= JACKAL.footprint_radius - (0.254**2 + 0.215**2) ** 0.5 < 1e-4


def test_the_two_wheel_robots_keep_a_circle() -> None:
    for name in ("diffbot", "turtlebot3_burger"):
        spec = load_robot_spec(name)
        assert spec.drive == "differential"
        assert not spec.footprint.is_box
        assert len(spec.wheel_offsets) == 2


def _jackal_with(tmp_path: Any, **changes: Any) -> RobotSpec:
    data = dict(load_yaml_mapping(sim_assets_dir() / "jackal.yaml"))
    data.update(changes)
    path = tmp_path / "robot.yaml"
    path.write_text(yaml.safe_dump(data), encoding="utf-8")
    return load_robot_file(path)


@pytest.mark.parametrize(
    ("changes", "field"),
    [
        ({"wheelbase": 0.0}, "wheelbase"),  # skid needs two axles
        ({"drive": "differential"}, "wheelbase"),  # one axle has no wheelbase
        ({"footprint_width": 0.0}, "footprint_width"),  # half a box
        ({"footprint_radius": 0.30}, "footprint_radius"),  # circle inside the box corners
        ({"footprint_length": 0.40}, "footprint_length"),  # wheels stick out ahead
        ({"footprint_width": 0.40}, "footprint_width"),  # wheels stick out sideways
        ({"drive": "tracked"}, "drive"),
    ],
)
def test_inconsistent_layouts_are_refused_naming_the_field(
    tmp_path: Any, changes: dict[str, Any], field: str
) -> None:
    with pytest.raises(InputFileError) as err:
        _jackal_with(tmp_path, **changes)
    assert err.value.field == field


def test_the_unchanged_file_is_accepted(tmp_path: Any) -> None:
    assert _jackal_with(tmp_path) == JACKAL


def test_replace_validates_too() -> None:
    with pytest.raises(ValueError, match="wheelbase"):
        dataclasses.replace(JACKAL, wheelbase=0.0)
