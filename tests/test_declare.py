"""Planner declarations: what they refuse, and what the package reads from them."""

from __future__ import annotations

from dataclasses import dataclass as plain_dataclass

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from pydantic.dataclasses import dataclass
from pydantic.fields import Field

from iapf.core.declare import DeclarationError, NoParams, Offers, PlannerDeclaration
from iapf.core.errors import InputFileError
from iapf.core.params import STRICT, param
from iapf.planners.robust import RobustParams
from iapf.sim import registry
from iapf.sim.laser_sight import LaserSight
from iapf.world.scenario import resolve_scenario, scenario_from_mapping


def _never(context: object) -> object:
    raise AssertionError("not built")


@dataclass(frozen=True, config=STRICT)
class _Unitless:
    gain: float = Field(1.0, description="a gain with no unit")


@dataclass(config=STRICT)
class _Thawed:
    gain: float = param(1.0, "1", "a gain")


@plain_dataclass(frozen=True)
class _NotPydantic:
    gain: float = 1.0


@pytest.mark.parametrize(
    ("kwargs", "says"),
    [
        ({"params": _Unitless}, "gain of _Unitless lack a unit or a description"),
        ({"params": _Thawed}, "not frozen"),
        ({"params": _NotPydantic}, "not a pydantic dataclass"),
        ({"output": "speed"}, "declares output 'speed'"),
        ({"factory": 3}, "factory that is not callable"),
        ({"name": ""}, "needs a name"),
    ],
)
def test_a_declaration_that_cannot_stand_is_refused_in_one_line(
    kwargs: dict[str, object], says: str
) -> None:
    args: dict[str, object] = {
        "name": "toy",
        "factory": _never,
        "params": NoParams,
        "output": "command",
    }
    args.update(kwargs)
    with pytest.raises(DeclarationError) as caught:
        PlannerDeclaration(**args)  # type: ignore[arg-type]
    assert says in str(caught.value)
    assert "\n" not in str(caught.value)


def test_a_sound_declaration_takes_its_name_as_its_section() -> None:
    found = PlannerDeclaration("toy", _never, NoParams, "command", Offers(moving=True))
    assert found.section == "toy"
    assert found.offers.names() == ("moving",)


def test_every_builtin_declares_what_its_planner_is() -> None:
    scene = resolve_scenario("EN1")
    for name in registry.BUILTIN_PLANNERS:
        found = registry.declaration(name)
        if name == "navigation-function":
            continue  # EN1 is no sphere world for it; its refusal is tested elsewhere
        planner = registry.make_planner(name, scene)
        assert planner.output == found.output
        assert callable(getattr(planner, "evaluate", None)) == found.offers.field, name


def _scene(planners: dict[str, object]) -> dict[str, object]:
    return {
        "name": "s",
        "start": {"x": 0.0, "y": 0.0},
        "goal": {"x": 3.0, "y": 0.0},
        "planners": planners,
    }


def test_a_builtin_s_section_reaches_its_planner() -> None:
    scene = scenario_from_mapping(_scene({"iapf-robust": {"safety": 0.12}}), "s.yaml")
    planner = registry.make_planner("iapf-robust", scene)
    assert planner.params == RobustParams(safety=0.12)  # type: ignore[union-attr]
    plain = registry.make_planner("iapf-robust", resolve_scenario("EN1"))
    assert plain.params == RobustParams()  # type: ignore[union-attr]


@pytest.mark.parametrize(
    ("name", "section", "field"),
    [
        ("dwa", {"dwa": {"samples_v": 1}}, "planners.dwa.samples_v"),
        ("route-iapf", {"route-iapf": {"lookahead": -1.0}}, "planners.route-iapf.lookahead"),
        ("navigation-function", {"navigation-function": {"swirl": True}}, None),
        ("iapf", {"dwaa": {"safety": 0.1}}, "planners.dwaa"),
    ],
)
def test_a_bad_builtin_section_names_the_file_and_field(
    name: str, section: dict[str, object], field: str | None
) -> None:
    scene = scenario_from_mapping(_scene(section), "s.yaml")
    with pytest.raises(InputFileError) as caught:
        registry.make_planner(name, scene)
    assert str(caught.value).startswith("s.yaml: planners.")
    if field is not None:
        assert caught.value.field == field


def test_dwa_s_section_holds_no_acceleration_limit_the_robot_spec_holds() -> None:
    scene = scenario_from_mapping(_scene({"dwa": {"accel_v": 2.0}}), "s.yaml")
    with pytest.raises(InputFileError, match=r"planners.dwa.accel_v: unknown key 'accel_v'"):
        registry.make_planner("dwa", scene)


def test_the_laser_rebuilds_exactly_the_planners_that_need_a_map() -> None:
    scene = resolve_scenario("EN1").model_copy(update={"sensing": "lidar"})
    for name in registry.BUILTIN_PLANNERS:
        if name == "navigation-function":
            continue  # built without obstacles it is fine, but keep the loop cheap
        sight = LaserSight(scene, name)
        assert sight.mapped == registry.declaration(name).offers.needs_map
    assert {n for n in registry.BUILTIN_PLANNERS if registry.needs_map(n)} == {
        "route-iapf",
        "route-dwa",
        "navigation-function",
    }


def test_a_planner_s_style_is_its_declared_one_or_a_default() -> None:
    from iapf.report.figures_style import planner_style

    assert planner_style("iapf", 5) == ("tab:blue", "IAPF")  # declared: the index is unused
    dwa = planner_style("dwa", 0)
    assert dwa[1] == "dwa"  # no declared style: its name, a colour of the cycle
    assert planner_style("dwa", 1)[0] != dwa[0]
    assert planner_style("no-such-planner", 0) == (dwa[0], "no-such-planner")  # not loadable


@settings(max_examples=40, deadline=None)
@given(value=st.floats(min_value=-1.0, max_value=1.0, allow_nan=False))
def test_a_section_value_reaches_the_planner_exactly_or_is_refused(value: float) -> None:
    data = _scene({"iapf-robust": {"safety": value}})
    if value < 0.0:  # RobustParams.safety >= 0
        with pytest.raises(InputFileError) as caught:
            registry.make_planner("iapf-robust", scenario_from_mapping(data, "s.yaml"))
        assert caught.value.field == "planners.iapf-robust.safety"
        return
    planner = registry.make_planner("iapf-robust", scenario_from_mapping(data, "s.yaml"))
    assert planner.params.safety == value  # type: ignore[union-attr]


def test_where_a_scenario_was_read_is_named_in_messages_but_no_part_of_it() -> None:
    en1 = resolve_scenario("EN1")
    again = scenario_from_mapping(en1.model_dump(mode="json"), "elsewhere.yaml")
    assert (en1.source, again.source) == (str(resolve_scenario("EN1").source), "elsewhere.yaml")
    assert en1.source.endswith("en1.yaml")
    assert again == en1
    assert hash(again) == hash(en1)
    moved = scenario_from_mapping({**en1.model_dump(mode="json"), "name": "EN1b"}, "b.yaml")
    assert moved != en1
