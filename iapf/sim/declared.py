"""A declared planner meets a scenario: its parameters from ``planners:``, its context.

:func:`section_params` validates the scenario's section of a planner
(``planners: NAME: {...}``, or the section the declaration names) as the declared
parameter type, strictly, as a scenario file is validated: a bad value is one
:class:`~iapf.core.errors.InputFileError` naming the file and ``planners.NAME.FIELD``.
:func:`context_of` builds the :class:`~iapf.core.declare.PlannerContext` a factory is
given.
"""

from __future__ import annotations

import difflib
from collections.abc import Iterable
from dataclasses import asdict
from typing import TypeVar

from iapf.core.declare import PlannerContext, PlannerDeclaration
from iapf.core.errors import InputFileError
from iapf.core.planning import ObstacleView
from iapf.world.scenario import Scenario
from iapf.world.scenario_validation import validate_strict

P = TypeVar("P")


def section_params(declaration: PlannerDeclaration[P], scenario: Scenario) -> P:
    """The parameters of ``declaration``'s planner in ``scenario``: its section
    validated as the declared type, or the type's defaults when there is none.

    Raises
    ------
    InputFileError
        The section has an unknown key, a wrong type or a value out of range.
    """
    given = scenario.planners.given(declaration.section)
    if isinstance(given, declaration.params):
        return given
    data = {} if given is None else given
    if not isinstance(data, dict):  # a typed section of another type: its values
        data = asdict(given)
    where = f"planners.{declaration.section}"
    try:
        params: P = validate_strict(declaration.params, data, scenario.source, {})
    except InputFileError as exc:
        field = f"{where}.{exc.field}" if exc.field else where
        raise InputFileError(scenario.source, field, exc.message, exc.more) from None
    return params


def check_sections(scenario: Scenario, sections: Iterable[str]) -> None:
    """Refuse a ``planners:`` section that names no declared planner's section.

    Parameters
    ----------
    sections
        Every declared section (built-ins and plug-ins).
    """
    known = sorted(set(sections))
    for section in scenario.planners.sections():
        if section not in known:
            hint = difflib.get_close_matches(section, known, n=1)
            raise InputFileError(
                scenario.source,
                f"planners.{section}",
                f"unknown key {section!r}: no planner reads this section"
                + (f"; did you mean {hint[0]!r}?" if hint else "")
                + f" (allowed: {', '.join(known)})",
            )


def context_of(scenario: Scenario, params: P) -> PlannerContext[P]:
    """What a factory is given for one run of ``scenario``, with ``params``."""
    obstacles = scenario.obstacles
    view = ObstacleView(
        tuple((float(o.centre[0]), float(o.centre[1])) for o in obstacles),
        tuple(float(o.radius) for o in obstacles),
        tuple((float(o.velocity[0]), float(o.velocity[1])) for o in obstacles),
    )
    start = scenario.start
    return PlannerContext(
        scene=scenario.name,
        start=(start.x, start.y, start.theta),
        goal=(scenario.goal.x, scenario.goal.y),
        obstacles=view,
        robot=scenario.robot,
        controller=scenario.controller,
        dt=scenario.simulation.dt,
        params=params,
    )
