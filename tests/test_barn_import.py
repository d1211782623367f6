"""The BARN importer against the real world files, and against hostile ones."""

from __future__ import annotations

import re
import time
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from iapf.core.errors import InputFileError
from iapf.world import barn, barn_files
from iapf.world.barn import (
    TASK,
    barn_mapping,
    barn_scenario,
    load_path_cells,
    load_world,
    optimal_path_length,
    path_clearance,
    path_file,
    world_file,
    world_indices,
    worlds_folder,
)

DATA = Path(__file__).parents[1] / "sim_assets" / "barn"

_MINIMAL = """<?xml version='1.0'?>
<sdf version='1.6'><world name='default'>
  <model name='ground_plane'><link name='link'><collision name='c'><geometry>
    <plane><normal>0 0 1</normal></plane></geometry></collision></link></model>
  <model name='unit_cylinder_0'><link name='link'><collision name='c'><geometry>
    <cylinder><radius>0.075</radius><length>1</length></cylinder></geometry></collision>
  </link></model>
  <state world_name='default'>
    <model name='unit_cylinder_0'><pose frame=''>-1.5 7.25 0 0 0 0</pose></model>
  </state>
</world></sdf>
"""


def _write(tmp_path: Path, text: str, name: str = "world_9.world") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def test_shipped_worlds_are_found() -> None:
    assert world_indices(DATA) == [0, 2, 250]


def test_the_worlds_are_found_in_a_barn_folder_beside_the_licence(tmp_path: Path) -> None:
    """A copy laid out as the challenge's ``worlds/`` (README and licence beside a
    ``BARN/`` folder of worlds) is read from its ``BARN/``; a folder holding neither
    is refused naming it."""
    assert worlds_folder(DATA) == DATA
    (tmp_path / "LICENSE").write_text("MIT")
    (tmp_path / "BARN").mkdir()
    _write(tmp_path / "BARN", _MINIMAL)
    assert worlds_folder(tmp_path) == tmp_path / "BARN"
    assert world_indices(worlds_folder(tmp_path)) == [9]
    empty = tmp_path / "empty"
    (empty / "BARN").mkdir(parents=True)
    with pytest.raises(InputFileError, match=r"holds no world_K\.world file") as caught:
        worlds_folder(empty)
    assert str(empty) in str(caught.value)


@pytest.mark.parametrize(("index", "count"), [(0, 209), (2, 234), (250, 365)])
def test_pose_count_of_the_real_files(index: int, count: int) -> None:
    world = load_world(world_file(DATA, index))
    text = world_file(DATA, index).read_text()
    # Counted independently: cylinder models defined in the file, each posed in <state>.
    assert len(set(re.findall(r"<model name='(unit_cylinder_\d+)'>", text))) == count
    assert len(world.cylinders) == count
    assert {c.radius for c in world.cylinders} == {0.075}


def test_poses_come_from_the_state_section() -> None:
    world = load_world(world_file(DATA, 0))
    first = world.cylinders[0]
    assert (first.name, first.x, first.y) == ("unit_cylinder_0", -0.075, 0.075)
    xs = [c.x for c in world.cylinders]
    ys = [c.y for c in world.cylinders]
    # The side walls and the back wall of the README.
    assert min(xs) == pytest.approx(-4.425)
    assert max(xs) == pytest.approx(-0.075)
    assert min(ys) == pytest.approx(0.075)


def test_state_pose_wins_over_the_model_pose(tmp_path: Path) -> None:
    text = _MINIMAL.replace(
        "<model name='unit_cylinder_0'><link",
        "<model name='unit_cylinder_0'><pose>9 9 0 0 0 0</pose><link",
    )
    (cylinder,) = load_world(_write(tmp_path, text)).cylinders
    assert (cylinder.x, cylinder.y) == (-1.5, 7.25)


def test_world_0_optimal_path_is_13_59_m() -> None:
    length = optimal_path_length(load_path_cells(path_file(DATA, 0)))
    assert length == pytest.approx(13.59, abs=5e-3)


def test_path_length_by_hand() -> None:
    # One cell at (c, r) = (15, 0): x = 15 * 0.15 - 0.075 - 4.5 = -2.325, y = 5.075.
    length = optimal_path_length(np.array([[15, 0]]))
    by_hand = np.hypot(-0.075, 2.075) + np.hypot(0.075, 7.925)
    assert length == pytest.approx(by_hand, rel=1e-12)


def test_optimal_path_is_clear_of_the_cylinders() -> None:
    for index in (0, 2, 250):
        world = load_world(world_file(DATA, index))
        clearance = path_clearance(world, load_path_cells(path_file(DATA, index)))
        assert 0 < clearance.narrowest <= clearance.mean
    hard = path_clearance(load_world(world_file(DATA, 250)), load_path_cells(path_file(DATA, 250)))
    easy = path_clearance(load_world(world_file(DATA, 0)), load_path_cells(path_file(DATA, 0)))
    assert hard.mean < easy.mean


def test_scenario_of_world_0() -> None:
    scenario = barn_scenario(DATA, 0, "diffbot")
    assert scenario.name == "BARN-0"
    assert len(scenario.obstacles) == 209
    assert (scenario.start.x, scenario.start.y, scenario.start.theta) == (-2.25, 3.0, 1.57)
    assert (scenario.goal.x, scenario.goal.y) == (-2.25, 13.0)
    assert scenario.controller.goal_tolerance == TASK.success_radius == 1.0
    assert scenario.simulation.time_limit == 100.0
    assert scenario.controller.v_max == scenario.robot.v_max


def test_scenario_refuses_an_unknown_robot() -> None:
    with pytest.raises(InputFileError, match="unknown robot"):
        barn_scenario(DATA, 0, "no-such-robot")


def test_mapping_is_plain_data() -> None:
    data = barn_mapping(load_world(world_file(DATA, 2)), 2, "diffbot")
    assert data["robot"] == "diffbot"
    assert len(data["obstacles"]) == 234
    assert all(isinstance(v, float) for o in data["obstacles"] for v in o["centre"])


_BILLION_LAUGHS = """<?xml version="1.0"?>
<!DOCTYPE lolz [<!ENTITY lol "lol"><!ENTITY lol2 "&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;">
<!ENTITY lol3 "&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;">
<!ENTITY lol4 "&lol3;&lol3;&lol3;&lol3;&lol3;&lol3;&lol3;&lol3;&lol3;&lol3;">
<!ENTITY lol9 "&lol4;&lol4;&lol4;&lol4;&lol4;&lol4;&lol4;&lol4;&lol4;&lol4;">]>
<sdf><world><state>&lol9;</state></world></sdf>
"""
_EXTERNAL = """<?xml version="1.0"?>
<!DOCTYPE sdf [<!ENTITY xxe SYSTEM "file:///etc/passwd">]>
<sdf><world><state><model name='a'><pose>&xxe;</pose></model></state></world></sdf>
"""
_EXTERNAL_DTD = """<?xml version="1.0"?>
<!DOCTYPE sdf SYSTEM "http://example.invalid/sdf.dtd">
<sdf><world><state/></world></sdf>
"""


@pytest.mark.parametrize(
    ("text", "message"),
    [
        (_BILLION_LAUGHS, "document type declaration"),
        (_EXTERNAL, "document type declaration"),
        (_EXTERNAL_DTD, "document type declaration"),
        ("<sdf><world><state>&undefined;</state></world></sdf>", "undefined entity"),
        ("<sdf><world><state></world></sdf>", "not well-formed XML at line 1"),
        ("", "not well-formed XML"),
        ("<gazebo><world><state/></world></gazebo>", "root element is <gazebo>"),
        ("<sdf version='1.6'/>", "no <world> element"),
        ("<sdf><world/></sdf>", "no <state> section"),
        (_MINIMAL.replace("<pose frame=''>-1.5 7.25 0 0 0 0</pose>", ""), "pose: missing"),
        (_MINIMAL.replace("-1.5 7.25 0 0 0 0", "-1.5 7.25"), "not six numbers"),
        (_MINIMAL.replace("-1.5 7.25 0 0 0 0", "nan 7.25 0 0 0 0"), "not finite"),
        (_MINIMAL.replace("-1.5 7.25 0 0 0 0", "x 7.25 0 0 0 0"), "not a number"),
        (_MINIMAL.replace("-1.5 7.25 0 0 0 0", "1e9 7.25 0 0 0 0"), "beyond"),
        (_MINIMAL.replace("<radius>0.075</radius>", ""), "radius: None is not a number"),
        (_MINIMAL.replace("<radius>0.075</radius>", "<radius>-1</radius>"), "not a radius"),
        (_MINIMAL.replace("<cylinder>", "<box><size>1 1 1</size></box><cylinder>"), "['box',"),
        (
            _MINIMAL.replace("<model name='unit_cylinder_0'><pose", "<model name='x'><pose"),
            "no pose for the cylinder model 'unit_cylinder_0'",
        ),
    ],
)
def test_hostile_or_malformed_world_is_one_line_naming_the_file(
    tmp_path: Path, text: str, message: str
) -> None:
    path = _write(tmp_path, text)
    start = time.perf_counter()
    with pytest.raises(InputFileError) as caught:
        load_world(path)
    assert time.perf_counter() - start < 1.0
    line = str(caught.value)
    assert "\n" not in line
    assert line.startswith(str(path))
    assert message in line


def test_external_entity_is_never_read(tmp_path: Path) -> None:
    secret = tmp_path / "secret.txt"
    secret.write_text("1 2 0 0 0 0")
    text = _EXTERNAL.replace("file:///etc/passwd", secret.as_uri())
    with pytest.raises(InputFileError, match="document type declaration"):
        load_world(_write(tmp_path, text))


def test_huge_world_file_is_refused(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(barn_files, "MAX_WORLD_BYTES", 1000)
    with pytest.raises(InputFileError, match="larger than the 1000-byte cap"):
        load_world(world_file(DATA, 0))


def test_folder_without_worlds_is_refused(tmp_path: Path) -> None:
    with pytest.raises(InputFileError, match=r"holds no world_K\.world"):
        world_indices(tmp_path)
    with pytest.raises(InputFileError, match="cannot list"):
        world_indices(tmp_path / "missing")


@pytest.mark.parametrize(
    ("array", "message"),
    [
        (np.zeros((3, 3)), r"shape \(3, 3\)"),
        (np.zeros((0, 2)), r"shape \(0, 2\)"),
        (np.zeros(4), r"shape \(4,\)"),
        (np.array([[1.0, np.nan]]), "NaN or inf"),
        (np.array([["a", "b"]]), "dtype <U1"),
        (np.array([[1e12, 0.0]]), "beyond"),
    ],
)
def test_bad_path_file_is_refused(tmp_path: Path, array: np.ndarray, message: str) -> None:
    path = tmp_path / "path_9.npy"
    np.save(path, array)
    with pytest.raises(InputFileError, match=message) as caught:
        load_path_cells(path)
    assert str(caught.value).startswith(str(path))


def test_pickled_path_file_is_refused_without_unpickling(tmp_path: Path) -> None:
    path = tmp_path / "path_9.npy"
    np.save(path, np.array([{"a": 1}], dtype=object), allow_pickle=True)
    with pytest.raises(InputFileError, match=r"not a \.npy array"):
        load_path_cells(path)


def test_npz_or_text_path_file_is_refused(tmp_path: Path) -> None:
    npz = tmp_path / "path_9.npy"
    with npz.open("wb") as handle:
        np.savez(handle, a=np.zeros((2, 2)))
    with pytest.raises(InputFileError, match="npz"):
        load_path_cells(npz)
    text = tmp_path / "path_8.npy"
    text.write_text("hello")
    with pytest.raises(InputFileError, match=r"not a \.npy array"):
        load_path_cells(text)
    with pytest.raises(InputFileError, match="cannot read"):
        load_path_cells(tmp_path / "missing.npy")


@settings(max_examples=60, deadline=None)
@given(st.text(max_size=300))
def test_any_text_gives_a_world_or_an_input_error(text: str) -> None:
    error = ""
    try:
        barn.parse_xml(text, "t.world")
    except InputFileError as exc:
        error = str(exc)
    assert "\n" not in error
