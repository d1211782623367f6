"""Parameter dataclasses: every field has a unit and a description; all are strict."""

from __future__ import annotations

import dataclasses
import math
import re
from typing import Any, Literal, get_origin

import pytest

from iapf.core.control import ControllerParams
from iapf.core.params import unit_of
from iapf.core.planners import IapfParams, TapfParams
from iapf.world.robot import RobotSpec
from iapf.world.settings import PhysicsParams, SimulationParams

CLASSES: list[type[Any]] = [
    TapfParams,
    IapfParams,
    ControllerParams,
    SimulationParams,
    PhysicsParams,
    RobotSpec,
]
FIELDS = [(cls, f.name) for cls in CLASSES for f in dataclasses.fields(cls)]
FIELD_IDS = [f"{cls.__name__}.{name}" for cls, name in FIELDS]
#: A unit: "1" (dimensionless) or SI symbols joined by *, / and ^ powers.
UNIT = re.compile(r"1|(1/)?[a-zA-Z]+(\^-?\d)?([*/][a-zA-Z]+(\^-?\d)?)*")


@pytest.mark.parametrize(("cls", "name"), FIELDS, ids=FIELD_IDS)
def test_every_field_has_a_unit_and_a_description(cls: type[Any], name: str) -> None:
    unit = unit_of(cls, name)
    assert unit is not None, f"{cls.__name__}.{name} has no unit"
    assert UNIT.fullmatch(unit), f"{cls.__name__}.{name}: odd unit {unit!r}"
    info = cls.__pydantic_fields__[name]
    assert info.description
    assert info.default is not dataclasses.MISSING


def test_unit_of_reports_missing_units() -> None:
    assert unit_of(TapfParams, "no_such_field") is None
    assert unit_of(int, "real") is None


@pytest.mark.parametrize("cls", CLASSES, ids=lambda c: c.__name__)
def test_strict_unknown_keys_and_defaults_round_trip(cls: type[Any]) -> None:
    with pytest.raises(ValueError, match="no_such_field"):
        cls(no_such_field=1.0)
    default = cls()
    assert cls(**dataclasses.asdict(default)) == default
    hash(default)  # frozen dataclasses are hashable: usable as cache keys


FLOAT_FIELDS = [(c, n) for c, n in FIELDS if c.__pydantic_fields__[n].annotation is float]


def test_the_non_finite_check_covers_every_numeric_field() -> None:
    # A field left out of FLOAT_FIELDS (a new numeric type, say) would escape the test below.
    others = {(c, n) for c, n in FIELDS} - set(FLOAT_FIELDS)
    # What is left cannot hold NaN or inf: text (a name), a switch (obstacle_size),
    # a choice of words (the speed law, the pose source) or an integer (a seed).
    for cls, name in others:
        kind = cls.__pydantic_fields__[name].annotation
        assert kind in (str, bool, int) or get_origin(kind) is Literal, (cls, name, kind)


@pytest.mark.parametrize(
    ("cls", "name"), FLOAT_FIELDS, ids=[f"{c.__name__}.{n}" for c, n in FLOAT_FIELDS]
)
@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_non_finite_refused(cls: type[Any], name: str, bad: float) -> None:
    with pytest.raises(ValueError, match=name):
        cls(**{name: bad})
