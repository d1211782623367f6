"""Parameter sweeps: a grid over planner (and loop) parameters, applied to scenarios.

A sweep axis is written ``NAME=V1,V2,...``. ``NAME`` is either qualified,
``SECTION.FIELD`` with SECTION a planner's section (each declared planner's, built in
or a plug-in: ``tapf``, ``iapf``, which ``iapf-literal`` shares, ``dwa``, ...; see
:class:`iapf.core.declare.PlannerDeclaration`), ``controller``, ``simulation`` or
``physics``, or a bare field name such as ``xi``, ``r`` or ``n``. A bare name applies
to the section of the run's own planner when that planner has the field (``xi`` sets
TAPF's ξ in a TAPF run and IAPF's ξ in an IAPF run), else to the first loop section
that has it. A run whose planner lacks a bare planner field (``n`` in a TAPF run) is
left unchanged, and the grid's copies of it collapse into one run by hash.

Overrides are applied by rebuilding the scenario from its mapping, so every value is
validated exactly as in a scenario file (``n = 0.5`` is refused: n >= 1).
"""

from __future__ import annotations

import difflib
import itertools
import math
import re
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from functools import cache
from types import MappingProxyType
from typing import Any, Final

from iapf.batch.errors import SweepError
from iapf.batch.spec import RunSpec, unique_specs
from iapf.core.control import ControllerParams
from iapf.core.errors import InputFileError
from iapf.sim.registry import RegistryError, declaration, planner_names, planner_sections
from iapf.world.caps import MAX_SWEEP_VALUES
from iapf.world.scenario import Scenario, scenario_from_mapping
from iapf.world.settings import PhysicsParams, SimulationParams

#: The loop's sections: name -> (path in the scenario mapping, parameter class).
LOOP_SECTIONS: Final[Mapping[str, tuple[tuple[str, ...], type]]] = MappingProxyType(
    {
        "controller": (("controller",), ControllerParams),
        "simulation": (("simulation",), SimulationParams),
        "physics": (("physics",), PhysicsParams),
    }
)
#: A sweep value: a decimal number, optionally signed, with an optional exponent.
_NUMBER: Final = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")


def sections() -> Mapping[str, tuple[tuple[str, ...], type]]:
    """Every sweep section: each declared planner's (under ``planners``), then the loop's."""
    return _sections(planner_names())


@cache
def _sections(names: tuple[str, ...]) -> Mapping[str, tuple[tuple[str, ...], type]]:
    """:func:`sections` for the registered ``names`` (read once per set of names)."""
    planners = {s: (("planners", s), cls) for s, cls in planner_sections().items()}
    return MappingProxyType({**planners, **LOOP_SECTIONS})


def _own_section(planner: str) -> str | None:
    """The section of ``planner``'s parameters (None when it cannot be loaded)."""
    try:
        return declaration(planner).section
    except RegistryError:
        return None


def _fields(section: str) -> list[str]:
    cls = sections()[section][1]
    return sorted(getattr(cls, "__pydantic_fields__", {}))


def _all_names() -> list[str]:
    qualified = [f"{s}.{f}" for s in sections() for f in _fields(s)]
    bare = sorted({f for s in sections() for f in _fields(s)})
    return bare + qualified


@dataclass(frozen=True)
class SweepAxis:
    """One swept parameter and its values.

    Attributes
    ----------
    name
        As given: bare (``xi``) or qualified (``iapf.xi``).
    values
        The values, in the unit of the field (see :func:`iapf.core.params.unit_of`).
    """

    name: str
    values: tuple[float, ...]

    def __post_init__(self) -> None:
        check_name(self.name)
        if not self.values:
            raise SweepError(f"sweep {self.name!r} has no values")


def check_name(name: str) -> None:
    """Raise :class:`SweepError` unless ``name`` is a known (bare or qualified) parameter."""
    known = sections()
    if "." in name:
        section, _, field = name.partition(".")
        if section not in known:
            raise SweepError(
                f"unknown sweep section {section!r} in {name!r}; choose from {', '.join(known)}"
            )
        if field in _fields(section):
            return
    elif any(name in _fields(s) for s in known):
        return
    hint = difflib.get_close_matches(name, _all_names(), n=1)
    bare = sorted({f for s in known for f in _fields(s)})
    raise SweepError(
        f"unknown sweep parameter {name!r}"
        + (f"; did you mean {hint[0]!r}?" if hint else "")
        + f" (parameters: {', '.join(bare)}; or SECTION.FIELD with SECTION in "
        + f"{', '.join(known)})"
    )


def parse_axis(text: str) -> SweepAxis:
    """Parse ``NAME=V1,V2,...`` into a :class:`SweepAxis`.

    Raises
    ------
    SweepError
        No ``=``, an unknown name, an empty or non-numeric value.
    """
    name, sep, rest = text.partition("=")
    name = name.strip()
    if not sep or not name:
        raise SweepError(f"sweep {text!r} is not of the form NAME=V1,V2,...")
    items = rest.split(",")
    if len(items) > MAX_SWEEP_VALUES:
        raise SweepError(
            f"sweep {name!r}: {len(items)} values; at most {MAX_SWEEP_VALUES} are allowed per axis"
        )
    values: list[float] = []
    for item in items:
        try:
            value = float(item)
        except ValueError:
            value = None
        if value is None or (math.isfinite(value) and not _NUMBER.fullmatch(item.strip())):
            # plain decimal numbers only: float() alone would read "1_0" as 10
            raise SweepError(f"sweep {name!r}: {item.strip()!r} is not a number") from None
        if not math.isfinite(value):
            raise SweepError(f"sweep {name!r}: values must be finite, got {item.strip()!r}")
        values.append(value)
    axis = SweepAxis(name, tuple(values))
    return axis


def check_axes(axes: Sequence[SweepAxis]) -> None:
    """Refuse two axes that would set the same parameter name."""
    names = [a.name for a in axes]
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise SweepError(f"parameter swept twice: {', '.join(dup)}")


def resolve(name: str, planner: str) -> tuple[str, str] | None:
    """(section, field) that ``name`` sets in a run of ``planner``; None if not applicable."""
    own = _own_section(planner)
    if "." in name:
        section, _, field = name.partition(".")
        if section not in LOOP_SECTIONS and section != own:
            return None  # another planner's section
        return section, field
    if own is not None and name in _fields(own):
        return own, name
    for section in LOOP_SECTIONS:
        if name in _fields(section):
            return section, name
    return None


def apply_overrides(
    scenario: Scenario, planner: str, overrides: Iterable[tuple[str, float]]
) -> tuple[Scenario, tuple[tuple[str, float], ...]]:
    """``scenario`` with ``overrides`` applied for a run of ``planner``.

    Returns
    -------
    scenario, applied
        The rebuilt (validated) scenario and the overrides that applied to it.

    Raises
    ------
    InputFileError
        A value is out of the field's range (the message names the field).
    """
    applied = [(n, v) for n, v in overrides if resolve(n, planner) is not None]
    if not applied:
        return scenario, ()
    data: dict[str, Any] = scenario.model_dump(mode="json")
    known = sections()
    for name, value in applied:
        target = resolve(name, planner)
        assert target is not None
        path, cls = known[target[0]]
        node = data
        for key in path:
            node = node.setdefault(key, {})  # a planner's section the scenario lacks
        annotation = cls.__pydantic_fields__[target[1]].annotation  # type: ignore[attr-defined]
        whole = annotation is int and value.is_integer()  # 9.0 for an int field is 9
        node[target[1]] = int(value) if whole else value
    where = "sweep " + ", ".join(f"{n}={v:g}" for n, v in applied)
    return scenario_from_mapping(data, f"{scenario.name} ({where})"), tuple(applied)


def grid(axes: Sequence[SweepAxis]) -> list[tuple[tuple[str, float], ...]]:
    """Every combination of the axes' values (one empty combination without axes)."""
    check_axes(axes)
    combos = itertools.product(*[[(a.name, v) for v in a.values] for a in axes])
    return [tuple(c) for c in combos]


def expand(
    scenarios: Sequence[tuple[Scenario, int]],
    planners: Sequence[str],
    plants: Sequence[str],
    axes: Sequence[SweepAxis] = (),
) -> list[RunSpec]:
    """All runs of ``scenarios × planners × grid(axes) × plants``, duplicates removed.

    Parameters
    ----------
    scenarios
        (scenario, seed) pairs; seed is 0 for scenes read from files.
    planners, plants
        Names, validated by :class:`RunSpec`.
    axes
        Sweep axes; none means each scenario's own parameters.

    Raises
    ------
    SweepError
        An unknown or repeated sweep parameter.
    iapf.core.errors.InputFileError
        A swept value out of range.
    """
    combos = grid(axes)
    specs: list[RunSpec] = []
    for scenario, seed in scenarios:
        for planner in planners:
            for combo in combos:
                try:
                    swept, applied = apply_overrides(scenario, planner, combo)
                except InputFileError as exc:
                    raise SweepError(f"bad sweep value: {exc}") from None
                for plant in plants:
                    specs.append(RunSpec(swept, planner, plant, seed, applied))
    return unique_specs(specs)
