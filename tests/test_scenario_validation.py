"""Scenario validation: every malformed file is refused, naming the file and the field."""

from __future__ import annotations

import copy
import math
import pickle
from pathlib import Path
from typing import Any

import pytest
import yaml
from conftest import BAD_SCENARIOS, bad_scenario_files, bad_scenario_table
from pydantic import ValidationError

from iapf.core.errors import InputFileError, format_field
from iapf.sim.registry import check_scenario
from iapf.world.scenario import (
    COORD_LIMIT,
    Scenario,
    bundled_scenarios,
    load_scenario,
    resolve_scenario,
    scenario_from_mapping,
)
from iapf.world.yamlio import MAX_YAML_BYTES

TABLE = bad_scenario_table()
FILES = bad_scenario_files()


def test_the_table_and_the_folder_agree() -> None:
    names = {p.name for p in FILES}
    assert names == set(TABLE), "every bad file needs an expected.toml entry, and vice versa"


@pytest.mark.parametrize("path", FILES, ids=lambda p: p.name)
def test_bad_file_is_refused_naming_the_field(path: Path) -> None:
    expected = TABLE[path.name]
    with pytest.raises(InputFileError) as info:
        # A planners: section that names no declared planner is the registry's to refuse.
        check_scenario(load_scenario(path))
    err = info.value
    assert err.field == expected["field"]
    assert expected["message"] in err.message
    assert err.path.name == expected.get("file", path.name)
    text = str(err)
    assert "\n" not in text
    assert text.startswith(str(err.path))
    if err.field:
        assert f": {err.field}: " in text


def test_huge_file_is_refused_before_parsing(tmp_path: Path) -> None:
    path = tmp_path / "huge.yaml"
    body = "name: huge\nstart: {x: 0, y: 0}\ngoal: {x: 1, y: 1}\n"
    path.write_text(body + "#" * (MAX_YAML_BYTES - len(body)) + "\n", encoding="utf-8")
    with pytest.raises(InputFileError, match="cap") as info:
        load_scenario(path)
    assert info.value.field == ""


def test_file_just_under_the_cap_is_read(tmp_path: Path) -> None:
    path = tmp_path / "big.yaml"
    body = "name: big\nstart: {x: 0, y: 0}\ngoal: {x: 1, y: 1}\n"
    path.write_text(body + "#" * (MAX_YAML_BYTES - len(body) - 1) + "\n", encoding="utf-8")
    assert path.stat().st_size == MAX_YAML_BYTES
    assert load_scenario(path).name == "big"


@pytest.mark.parametrize(
    "path", [Path("/nonexistent/scenario.yaml"), BAD_SCENARIOS], ids=["missing", "directory"]
)
def test_unreadable_path_is_an_input_error(path: Path) -> None:
    with pytest.raises(InputFileError, match="cannot read file"):
        load_scenario(path)


@pytest.mark.parametrize("path", list(bundled_scenarios()), ids=lambda p: p.stem)
def test_bundled_scenarios_load(path: Path) -> None:
    scenario = load_scenario(path)
    assert scenario.name.lower() == path.stem
    assert scenario.obstacles
    assert resolve_scenario(path.stem.upper()) == scenario
    assert resolve_scenario(path) == scenario


def test_six_bundled_environments() -> None:
    assert [p.stem for p in bundled_scenarios()] == [f"en{k}" for k in range(1, 7)]


def test_unknown_bundled_name_lists_the_bundled_ones() -> None:
    with pytest.raises(InputFileError, match="EN1") as info:
        resolve_scenario("EN9")
    assert "not a bundled scenario" in info.value.message


# Unknown keys at every depth, through scenario_from_mapping, with the right hint.
UNKNOWN_KEYS = [
    ((), "obstacle", "obstacles"),
    (("start",), "thta", "theta"),
    (("goal",), "xx", "x"),
    (("obstacles", 1), "raduis", "radius"),
    (("obstacles", 0), "velocty", "velocity"),
    (("planners", "iapf"), "xii", "xi"),
    (("planners", "iapf"), "eta_per_x", "eta_per_xi"),
    (("planners", "tapf"), "etaa", "eta"),
    (("controller",), "omega_mx", "omega_max"),
    (("controller",), "goal_tolerence", "goal_tolerance"),
    (("simulation",), "dtt", "dt"),
    (("simulation",), "stuck_windw", "stuck_window"),
    (("physics",), "gravty", "gravity"),
    (("physics",), "physics_dtt", "physics_dt"),
    (("robot",), "trak", "track"),
]


def _set(data: dict[str, Any], loc: tuple[str | int, ...], key: str, value: Any) -> None:
    node: Any = data
    for part in loc:
        node = node.setdefault(part, {}) if isinstance(part, str) else node[part]
    node[key] = value


@pytest.mark.parametrize(("loc", "key", "hint"), UNKNOWN_KEYS, ids=lambda v: str(v))
def test_unknown_key_is_named_with_a_hint(
    valid_mapping: dict[str, Any], loc: tuple[str | int, ...], key: str, hint: str
) -> None:
    _set(valid_mapping, loc, key, 1.0)
    with pytest.raises(InputFileError) as info:
        scenario_from_mapping(valid_mapping, "here.yaml")
    err = info.value
    assert err.field == format_field((*loc, key))
    assert f"unknown key {key!r}; did you mean {hint!r}?" in err.message
    assert "allowed:" in err.message


def test_unknown_key_without_a_close_match_lists_the_allowed(
    valid_mapping: dict[str, Any],
) -> None:
    valid_mapping["controller"] = {"zzzzzz": 1}
    with pytest.raises(InputFileError) as info:
        scenario_from_mapping(valid_mapping)
    assert "did you mean" not in info.value.message
    assert "allowed: goal_tolerance, k_alpha, k_rho, law, omega_max, v_max" in info.value.message


def test_unknown_key_is_reported_before_the_missing_field_it_causes(
    valid_mapping: dict[str, Any],
) -> None:
    valid_mapping["goal"] = {"x": 10.0, "why": 5.0}  # y misspelled: y is missing as well
    with pytest.raises(InputFileError) as info:
        scenario_from_mapping(valid_mapping)
    assert info.value.field == "goal.why"
    assert "(and 1 more problem; iapf -v lists them)" in str(info.value)
    assert info.value.more == ("goal.y: required field is missing",)


# Values, one field at a time.
BAD_VALUES = [
    (("obstacles", 0, "radius"), -1.0, "greater than 0"),
    (("obstacles", 0, "radius"), 0.0, "greater than 0"),
    (("obstacles", 0, "radius"), math.nan, "finite"),
    (("obstacles", 0, "radius"), math.inf, "finite"),
    (("obstacles", 1, "centre"), [math.nan, 1.0], "finite"),
    (("obstacles", 1, "velocity"), [0.0, -math.inf], "finite"),
    (("obstacles", 1, "centre"), [1.0], "list of 2 numbers"),
    (("start", "x"), math.inf, "finite"),
    (("start", "theta"), math.nan, "finite"),
    (("goal", "y"), -math.inf, "finite"),
    (("goal", "y"), 2 * COORD_LIMIT, "less than or equal"),
    (("simulation", "dt"), 0.0, "greater than 0"),
    (("simulation", "dt"), -0.01, "greater than 0"),
    (("simulation", "time_limit"), math.nan, "finite"),
    (("controller", "v_max"), 0.0, "greater than 0"),
    (("controller", "goal_tolerance"), math.inf, "finite"),
    (("planners", "iapf", "r"), -1.5, "greater than 0"),
    (("planners", "tapf", "eta"), math.nan, "finite"),
    (("physics", "physics_dt"), 0.0, "greater than 0"),
    (("robot", "footprint_radius"), 0.0, "greater than 0"),
    (("name",), "", "at least 1 character"),
]


@pytest.mark.parametrize(("loc", "value", "message"), BAD_VALUES, ids=lambda v: str(v))
def test_bad_value_is_named(
    valid_mapping: dict[str, Any], loc: tuple[str | int, ...], value: Any, message: str
) -> None:
    _set(valid_mapping, loc[:-1], str(loc[-1]), value)
    with pytest.raises(InputFileError) as info:
        scenario_from_mapping(valid_mapping, "f.yaml")
    assert info.value.field.startswith(format_field(loc))
    assert message in info.value.message


WRONG_TYPES = [
    (("obstacles", 0, "radius"), "0.5"),
    (("obstacles", 0, "radius"), True),
    (("obstacles", 0, "radius"), None),
    (("obstacles", 0, "centre"), "5, 5"),
    (("obstacles", 0, "centre"), {"x": 5, "y": 5}),
    (("start",), [0.0, 5.0]),
    (("start", "x"), "zero"),
    (("goal",), "there"),
    (("obstacles",), {"centre": [5, 5], "radius": 0.5}),
    (("allow_overlap",), "yes"),
    (("allow_overlap",), 1),
    (("name",), 7),
    (("planners",), []),
    (("planners", "iapf"), 2.0),
    (("controller",), "fast"),
    (("simulation", "dt"), "0.01"),
    (("robot",), 3),
]


@pytest.mark.parametrize(("loc", "value"), WRONG_TYPES, ids=lambda v: str(v))
def test_wrong_type_is_named(
    valid_mapping: dict[str, Any], loc: tuple[str, ...] | tuple[str | int, ...], value: Any
) -> None:
    _set(valid_mapping, loc[:-1], str(loc[-1]), value)
    with pytest.raises(InputFileError) as info:
        scenario_from_mapping(valid_mapping, "f.yaml")
    assert info.value.field.startswith(format_field(loc))
    assert "must be" in info.value.message


def test_geometry_start_inside_obstacle(valid_mapping: dict[str, Any]) -> None:
    valid_mapping["start"] = {"x": 5.0, "y": 3.4}
    with pytest.raises(InputFileError, match=r"inside obstacles\[1\]") as info:
        scenario_from_mapping(valid_mapping)
    assert info.value.field == "start"


def test_geometry_goal_inside_obstacle(valid_mapping: dict[str, Any]) -> None:
    valid_mapping["goal"] = {"x": 5.0, "y": 6.5}
    with pytest.raises(InputFileError, match=r"inside obstacles\[0\]") as info:
        scenario_from_mapping(valid_mapping)
    assert info.value.field == "goal"


def test_footprint_counts_for_start_and_goal(valid_mapping: dict[str, Any]) -> None:
    # 0.6 m from the centre of a 0.5 m obstacle: clear of it, but not with a 0.2 m footprint.
    valid_mapping["goal"] = {"x": 5.0, "y": 5.9}
    with pytest.raises(InputFileError) as info:
        scenario_from_mapping(valid_mapping)
    assert info.value.field == "goal"
    # a smaller robot (its wheels and casters inside its footprint) fits there
    small = {"footprint_radius": 0.09, "track": 0.1, "wheel_width": 0.02, "wheel_radius": 0.03}
    valid_mapping["robot"] = small | {"caster_radius": 0.02}
    assert scenario_from_mapping(valid_mapping).goal.y == 5.9


def test_overlap_refused_unless_allowed(valid_mapping: dict[str, Any]) -> None:
    valid_mapping["obstacles"].append({"centre": [5.2, 6.0], "radius": 0.3})
    with pytest.raises(InputFileError, match=r"overlaps obstacles\[0\]") as info:
        scenario_from_mapping(valid_mapping)
    assert info.value.field == "obstacles[2]"
    assert "allow_overlap" in info.value.message
    valid_mapping["allow_overlap"] = True
    assert len(scenario_from_mapping(valid_mapping).obstacles) == 3


def test_touching_obstacles_do_not_overlap(valid_mapping: dict[str, Any]) -> None:
    valid_mapping["obstacles"] = [
        {"centre": [5.0, 6.0], "radius": 0.5},
        {"centre": [5.0, 5.0], "radius": 0.5},
    ]
    assert len(scenario_from_mapping(valid_mapping).obstacles) == 2


def test_valid_mapping_round_trip(valid_mapping: dict[str, Any]) -> None:
    scenario = scenario_from_mapping(copy.deepcopy(valid_mapping))
    assert scenario.obstacles[1].velocity == (-0.1, 0.0)
    assert scenario.obstacles[1].moving
    assert not scenario.obstacles[0].moving
    assert scenario.obstacle_positions(2.0)[1] == pytest.approx((4.8, 3.5))
    assert scenario.obstacle_positions(0.0) == [(5.0, 6.5), (5.0, 3.5)]
    again = scenario_from_mapping(scenario.model_dump(mode="json"))
    assert again == scenario


def test_integers_are_numbers(valid_mapping: dict[str, Any]) -> None:
    valid_mapping["start"] = {"x": 0, "y": 5}
    valid_mapping["simulation"] = {"time_limit": 60}
    scenario = scenario_from_mapping(valid_mapping)
    assert isinstance(scenario.start.x, float)
    assert scenario.simulation.time_limit == 60.0


def test_direct_construction_still_validates() -> None:
    with pytest.raises(ValidationError, match="inside obstacles"):
        Scenario.model_validate(
            {
                "name": "x",
                "start": {"x": 0, "y": 0},
                "goal": {"x": 1, "y": 0},
                "obstacles": [{"centre": [0, 0], "radius": 0.5}],
            }
        )


def test_robot_by_name_path_or_mapping(tmp_path: Path, valid_mapping: dict[str, Any]) -> None:
    valid_mapping["robot"] = "diffbot"
    by_name = scenario_from_mapping(valid_mapping).robot
    assert by_name.track == pytest.approx(0.30)
    spec = tmp_path / "specs" / "wide.yaml"
    spec.parent.mkdir()
    spec.write_text("name: wide\ntrack: 0.5\nfootprint_radius: 0.3\n", encoding="utf-8")
    valid_mapping["robot"] = "specs/wide.yaml"  # relative to the scenario file
    scenario_file = tmp_path / "s.yaml"
    scenario_file.write_text(yaml.safe_dump(valid_mapping), encoding="utf-8")
    assert load_scenario(scenario_file).robot.track == 0.5
    valid_mapping["robot"] = {"track": 0.4, "footprint_radius": 0.25}
    assert scenario_from_mapping(valid_mapping).robot.track == 0.4


def test_bad_robot_spec_names_its_file_and_the_scenario(tmp_path: Path) -> None:
    (tmp_path / "r.yaml").write_text("track: fast\n", encoding="utf-8")
    scenario_file = tmp_path / "s.yaml"
    scenario_file.write_text(
        "name: s\nstart: {x: 0, y: 0}\ngoal: {x: 1, y: 0}\nrobot: r.yaml\n", encoding="utf-8"
    )
    with pytest.raises(InputFileError) as info:
        load_scenario(scenario_file)
    assert info.value.path == tmp_path / "r.yaml"
    assert info.value.field == "track"
    assert str(scenario_file) in info.value.message


def test_missing_robot_spec_file(tmp_path: Path, valid_mapping: dict[str, Any]) -> None:
    valid_mapping["robot"] = "nowhere.yaml"
    with pytest.raises(InputFileError, match="cannot read file"):
        scenario_from_mapping(valid_mapping, tmp_path / "s.yaml")


def test_input_file_error_survives_pickling() -> None:
    err = InputFileError("a/b.yaml", "obstacles[1].radius", "must be\n greater than 0")
    again = pickle.loads(pickle.dumps(err))
    assert (again.path, again.field, again.message) == (
        Path("a/b.yaml"),
        "obstacles[1].radius",
        "must be greater than 0",
    )
    assert str(again) == "a/b.yaml: obstacles[1].radius: must be greater than 0"


@pytest.mark.parametrize(
    ("loc", "text"),
    [
        ((), ""),
        (("a",), "a"),
        (("obstacles", 1, "radius"), "obstacles[1].radius"),
        (("obstacles", 0, "velocity", 1), "obstacles[0].velocity[1]"),
        (("planners", "iapf", "xi"), "planners.iapf.xi"),
    ],
)
def test_format_field(loc: tuple[str | int, ...], text: str) -> None:
    assert format_field(loc) == text


def test_yaml_1_2_numbers_and_booleans_in_a_scenario(tmp_path: Path) -> None:
    path = tmp_path / "s.yaml"
    path.write_text(
        "name: s\nstart: {x: 0, y: 0}\ngoal: {x: 1e1, y: 0}\n"
        "simulation: {stuck_progress: 1e-3, time_limit: 6.0e1}\nallow_overlap: false\n",
        encoding="utf-8",
    )
    scenario = load_scenario(path)
    assert scenario.goal.x == 10.0
    assert scenario.simulation.stuck_progress == 1e-3
    assert scenario.simulation.time_limit == 60.0
    path.write_text(path.read_text(encoding="utf-8").replace("false", "no"), encoding="utf-8")
    with pytest.raises(InputFileError, match="valid boolean") as info:
        load_scenario(path)
    assert info.value.field == "allow_overlap"
