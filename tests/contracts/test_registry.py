"""The registries: built-ins, entry point discovery, and every way a registration can fail.

Third-party registrations are staged as fake installed distributions: a
``*.dist-info`` folder (``METADATA`` and ``entry_points.txt``) beside the module it
names, in a temporary folder that the registry (and the import system) is pointed at.
"""

from __future__ import annotations

import os
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import pytest

from iapf.analysis.minima import scene_minima
from iapf.batch.errors import BatchError
from iapf.batch.spec import RunSpec
from iapf.batch.sweep import resolve
from iapf.cli import main
from iapf.core.errors import IapfError
from iapf.sim import registry
from iapf.sim.loop import Reason, simulate
from iapf.sim.registry import (
    BUILTIN_PLANNERS,
    BUILTIN_PLANTS,
    PLANNER_GROUP,
    PLANT_GROUP,
    Registry,
    RegistryError,
    check_planner,
    check_plant,
    make_planner,
    make_plant,
)
from iapf.world.scenario import Scenario, scenario_from_mapping

REPO = Path(__file__).resolve().parents[2]

TOY = '''
from typing import ClassVar
import math

from pydantic.dataclasses import dataclass

from iapf.api import STRICT, Command, Offers, PlannerDeclaration, param


@dataclass(frozen=True, config=STRICT)
class ToyParams:
    fraction: float = param(0.2, "1", "Speed as a fraction of the speed limit", gt=0, le=1)


class Toy:
    """Heads straight for the goal at a fraction of the speed limit."""

    name = "toy"
    output: ClassVar[str] = "command"

    def __init__(self, v):
        self.v = v

    def command(self, pose, goal, obstacles):
        heading = math.atan2(goal[1] - pose.y, goal[0] - pose.x)
        turn = math.atan2(math.sin(heading - pose.theta), math.cos(heading - pose.theta))
        return Command(self.v, 2.0 * turn)


def make(context):
    return Toy(context.params.fraction * context.controller.v_max)


def declare(factory, output="command", name="toy", offers=Offers()):
    return PlannerDeclaration(name, factory, ToyParams, output, offers, "A toy.")


TOY = declare(make)


class Nameless(Toy):
    name = "somebody-else"


class Outputless:
    name = "toy"


class Silent:
    name = "toy"
    output = "command"


def failing(context):
    raise KeyError("no such parameter")


def two(context, extra):
    return Toy(0.1)


NAMELESS = declare(lambda context: Nameless(0.1))
OUTPUTLESS = declare(lambda context: Outputless())
SILENT = declare(lambda context: Silent())
FAILING = declare(failing)
TWO = declare(two)
FORCE_CLAIMED = declare(make, output="force")
FIELD_CLAIMED = declare(make, offers=Offers(field=True))
OTHER_NAME = declare(make, name="toy2")


def make_plant():
    return object()


NOT_A_DECLARATION = 3
'''


def fake_distribution(root: Path, name: str, group: str, points: dict[str, str]) -> Path:
    """An installed distribution ``name`` with entry points ``points`` in ``group``."""
    info = root / f"{name.replace('-', '_')}-1.0.dist-info"
    info.mkdir(parents=True)
    (info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {name}\nVersion: 1.0\n")
    lines = [f"[{group}]", *(f"{key} = {value}" for key, value in points.items())]
    (info / "entry_points.txt").write_text("\n".join(lines) + "\n")
    (root / "toy_plugin.py").write_text(TOY)
    return root


@pytest.fixture
def site(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """A folder on ``sys.path`` where fake distributions go."""
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.delitem(sys.modules, "toy_plugin", raising=False)
    return tmp_path


def planners_in(site: Path) -> Registry:
    return Registry("planner", PLANNER_GROUP, BUILTIN_PLANNERS, check_planner, (str(site),))


def open_field() -> Scenario:
    return scenario_from_mapping(
        {"name": "open", "start": {"x": 0.0, "y": 0.0, "theta": 2.0}, "goal": {"x": 3.0, "y": 1.0}}
    )


def test_every_builtin_planner_builds_under_its_name() -> None:
    scenario = open_field()
    for name in BUILTIN_PLANNERS:
        planner = make_planner(name, scenario)
        assert planner.name == name
        assert planner.output in ("force", "command")


def test_the_kinematic_plant_builds_and_refuses_options_it_does_not_take() -> None:
    assert make_plant("kinematic").name == "kinematic"
    with pytest.raises(RegistryError, match=r"plant 'kinematic' .*does not take \(gui=\.\.\.\)"):
        make_plant("kinematic", gui=True)


def test_unknown_names_are_refused_with_a_hint() -> None:
    with pytest.raises(
        RegistryError, match=r"unknown planner 'iapf_literal'; did you mean 'iapf-literal'"
    ):
        make_planner("iapf_literal", open_field())
    with pytest.raises(RegistryError, match="unknown plant 'gazebo'"):
        make_plant("gazebo")


def test_a_distribution_s_entry_point_is_found_and_runs(site: Path) -> None:
    fake_distribution(site, "toy-dist", PLANNER_GROUP, {"toy": "toy_plugin:TOY"})
    planners = planners_in(site)
    assert planners.names() == (*BUILTIN_PLANNERS, "toy")
    assert planners.entry("toy").origin == "distribution toy-dist 1.0"
    planner = make_planner("toy", open_field(), planners)
    result = simulate(open_field(), planner, make_plant("kinematic"))
    assert result.reason is Reason.REACHED
    assert result.planner == "toy"
    assert result.trajectory.v[:-1].max() == pytest.approx(0.2 * open_field().controller.v_max)


def test_the_default_registries_read_sys_path_and_the_cli_offers_the_name(
    site: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    fake_distribution(site, "toy-dist", PLANNER_GROUP, {"toy": "toy_plugin:TOY"})
    registry.refresh()
    try:
        assert "toy" in registry.planner_names()
        scenario_file = tmp_path / "open.yaml"
        scenario_file.write_text(
            "name: open\nstart: {x: 0, y: 0, theta: 2.0}\ngoal: {x: 3, y: 1}\n"
        )
        status = main(["run", str(scenario_file), "--planner", "toy", "--out", str(tmp_path / "o")])
        assert status == 0
        assert "open toy kinematic: reached" in capsys.readouterr().out
        spec = RunSpec(open_field(), "toy", "kinematic")  # batch validation reads it too
        assert spec.label == "open/toy/kinematic"
        with pytest.raises(BatchError, match="unknown planner 'toys'"):
            RunSpec(open_field(), "toys", "kinematic")
    finally:
        sys.path.remove(str(site))
        registry.refresh()
    assert "toy" not in registry.planner_names()


def test_a_field_map_of_a_planner_without_a_field_is_refused(site: Path) -> None:
    fake_distribution(site, "toy-dist", PLANNER_GROUP, {"toy": "toy_plugin:TOY"})
    toy = make_planner("toy", open_field(), planners_in(site))
    with pytest.raises(IapfError, match="planner 'toy' has no potential field to map"):
        scene_minima(open_field(), toy)
    assert scene_minima(open_field(), "tapf", resolution=0.2).planner == "tapf"


def test_a_sweep_sets_only_loop_parameters_for_a_planner_without_a_section() -> None:
    assert resolve("xi", "toy") is None
    assert resolve("iapf.xi", "toy") is None
    assert resolve("time_limit", "toy") == ("simulation", "time_limit")
    assert resolve("xi", "tapf") == ("tapf", "xi")  # a built-in still gets its own


def test_a_name_claimed_by_a_builtin_and_a_distribution_is_refused(site: Path) -> None:
    fake_distribution(site, "shadow", PLANNER_GROUP, {"tapf": "toy_plugin:TOY"})
    planners = planners_in(site)
    assert planners.names().count("tapf") == 1
    with pytest.raises(RegistryError) as caught:
        make_planner("tapf", open_field(), planners)
    message = str(caught.value)
    assert "planner name 'tapf' is claimed 2 times" in message
    assert "built in" in message
    assert "distribution shadow 1.0" in message
    assert "\n" not in message
    assert make_planner("iapf", open_field(), planners).name == "iapf"  # the others still work


def test_a_name_claimed_by_two_distributions_is_refused(site: Path) -> None:
    fake_distribution(site / "a", "first", PLANNER_GROUP, {"toy": "toy_plugin:TOY"})
    fake_distribution(site / "b", "second", PLANNER_GROUP, {"toy": "toy_plugin:TOY"})
    planners = Registry(
        "planner",
        PLANNER_GROUP,
        BUILTIN_PLANNERS,
        check_planner,
        (str(site / "a"), str(site / "b")),
    )
    with pytest.raises(RegistryError, match=r"claimed 2 times.*first 1\.0.*second 1\.0"):
        planners.require("toy")


@pytest.mark.parametrize(
    ("value", "says"),
    [
        (
            "no_such_module:make",
            "cannot be loaded: ModuleNotFoundError: No module named 'no_such_module'",
        ),
        ("toy_plugin:no_such_factory", "cannot be loaded: AttributeError"),
        ("toy_plugin", "must be given as 'module:attribute'"),
        ("toy_plugin:NOT_A_DECLARATION", "is a int, not an iapf.api.PlannerDeclaration"),
        ("toy_plugin:make", "is a function, not an iapf.api.PlannerDeclaration"),
        ("toy_plugin:OTHER_NAME", "declares the name 'toy2'; it must be 'toy'"),
        ("toy_plugin:FAILING", "failed: KeyError: 'no such parameter'"),
        ("toy_plugin:NAMELESS", "named 'somebody-else'; its name attribute must be 'toy'"),
        ("toy_plugin:OUTPUTLESS", "whose output is None; a planner's output must be"),
        ("toy_plugin:SILENT", "with output 'command' but no command() method"),
        ("toy_plugin:FORCE_CLAIMED", "declares output 'force' but its factory returned a Toy"),
        ("toy_plugin:FIELD_CLAIMED", "declares a field to map but its Toy has no evaluate"),
        (
            "toy_plugin:TWO",
            "its factory does not take (PlannerContext): missing a required argument: 'extra'",
        ),
    ],
)
def test_a_broken_planner_registration_is_one_clear_line(site: Path, value: str, says: str) -> None:
    fake_distribution(site, "broken", PLANNER_GROUP, {"toy": value})
    with pytest.raises(RegistryError) as caught:
        make_planner("toy", open_field(), planners_in(site))
    assert says in str(caught.value)
    assert "\n" not in str(caught.value)
    assert isinstance(caught.value, IapfError)  # the CLI's exit status 2


def test_a_plant_factory_returning_no_plant_is_refused(site: Path) -> None:
    fake_distribution(site, "broken", PLANT_GROUP, {"nothing": "toy_plugin:make_plant"})
    plants = Registry("plant", PLANT_GROUP, BUILTIN_PLANTS, check_plant, (str(site),))
    assert plants.names() == (*BUILTIN_PLANTS, "nothing")
    with pytest.raises(RegistryError, match=r"lacks reset\(\), step\(\), close\(\), state"):
        plants.build("nothing")


def test_the_cli_reports_a_broken_plugin_in_one_line_and_exits_2(tmp_path: Path) -> None:
    fake_distribution(tmp_path, "broken", PLANNER_GROUP, {"toy": "no_such_module:make"})
    env = dict(os.environ, PYTHONPATH=str(tmp_path))
    done = subprocess.run(
        [
            sys.executable,
            "-m",
            "iapf",
            "run",
            "EN1",
            "--planner",
            "toy",
            "--out",
            str(tmp_path / "o"),
        ],
        capture_output=True,
        text=True,
        env=env,
        timeout=120,
        check=False,
    )
    assert done.returncode == 2, done.stderr
    assert "Traceback" not in done.stderr
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1
    assert lines[0].startswith("iapf: error: planner 'toy'")
    assert not (tmp_path / "o").exists()


def _modules_after(code: str) -> set[str]:
    done = subprocess.run(
        [sys.executable, "-c", code + "\nimport sys; print('\\n'.join(sys.modules))"],
        capture_output=True,
        text=True,
        check=True,
        timeout=120,
    )
    return set(done.stdout.split())


def test_listing_and_building_the_rest_never_imports_pybullet() -> None:
    loaded = _modules_after(
        "from iapf.sim.registry import *\n"
        "from iapf.world.scenario import resolve_scenario\n"
        "s = resolve_scenario('EN1')\n"
        "assert 'bullet' in plant_names()\n"
        "[make_planner(n, s) for n in planner_names()]\n"
        "make_plant('kinematic').reset(s)\n"
    )
    assert "iapf.sim.registry" in loaded
    assert "pybullet" not in loaded
    assert not any(m.startswith("iapf.physics") for m in loaded)


@pytest.mark.physics
def test_the_bullet_plant_loads_pybullet_when_asked_for() -> None:
    loaded = _modules_after(
        "from iapf.sim.registry import make_plant\nmake_plant('bullet').close()\n"
    )
    assert "pybullet" in loaded


@pytest.mark.physics
def test_the_docs_table_is_the_registry_s() -> None:
    text = (REPO / "docs" / "plugins.md").read_text(encoding="utf-8")
    assert registry.builtin_table() in text, (
        "docs/plugins.md is out of date: run `python scripts/plugins_table.py` to regenerate it"
    )


@pytest.fixture(autouse=True)
def _fresh_discovery() -> Iterator[None]:
    yield
    registry.refresh()
