"""A planner's declaration: its name, factory, parameter type, output and offers.

Every planner, built in or a plug-in, is declared once, next to its code, by a
:class:`PlannerDeclaration`. Everything else about it is read from there: the
scenario's ``planners: NAME: {...}`` section (validated as the declared parameter
type), the ``--sweep`` sections, ``iapf field``'s choices and ``evaluate``'s field
maps (only planners that offer a field), the laser's map rebuilds (planners that need
a map), the plot style and the planners table of ``docs/plugins.md``.

The factory receives a :class:`PlannerContext`: what the loop knows of the run when it
builds the planner (the robot spec, the obstacles at t = 0, the start and goal, the
controller's limits, the control period and the planner's validated parameters). It
is built from the scenario by :func:`iapf.sim.registry.make_planner`; nothing here
imports the scenario's layer.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field, fields
from typing import Generic, Protocol, TypeVar

from pydantic.dataclasses import dataclass as pydantic_dataclass

from iapf.core.control import ControllerParams
from iapf.core.errors import IapfError
from iapf.core.footprint import Footprint
from iapf.core.params import STRICT
from iapf.core.planning import ObstacleView, Output, Planner
from iapf.core.shield import Motion

P = TypeVar("P")


class DeclarationError(IapfError, ValueError):
    """A declaration that cannot stand (one line: which declaration and why)."""


@pydantic_dataclass(frozen=True, config=STRICT)
class NoParams:
    """The parameter type of a planner that takes none (its section must be empty)."""


class RobotView(Protocol):
    """What a planner may read of the robot spec (:class:`iapf.world.robot.RobotSpec`
    keeps it), in SI units."""

    @property
    def footprint_radius(self) -> float:
        """Radius of the robot's bounding circle [m]."""
        ...

    @property
    def footprint(self) -> Footprint:
        """The outline the planner keeps clear (a circle or a box)."""
        ...

    @property
    def v_max(self) -> float:
        """Linear speed limit [m/s]."""
        ...

    @property
    def omega_max(self) -> float:
        """Turn-rate limit [rad/s]."""
        ...

    @property
    def a_max(self) -> float:
        """Linear acceleration limit [m/s^2]."""
        ...

    @property
    def alpha_max(self) -> float:
        """Angular acceleration limit [rad/s^2]."""
        ...

    @property
    def max_wheel_speed(self) -> float:
        """Wheel speed limit [rad/s]."""
        ...

    @property
    def wheel_radius(self) -> float:
        """Radius of each driven wheel [m]."""
        ...

    @property
    def track(self) -> float:
        """Distance between the wheels' contact points [m]."""
        ...

    def motion(self, controller: ControllerParams) -> Motion:
        """The command limits a planner plans with (speeds capped by ``controller``,
        accelerations, the wheels' limit, the outline), all from the spec."""
        ...


@dataclass(frozen=True)
class PlannerContext(Generic[P]):
    """What a factory is given to build a planner for one run.

    Attributes
    ----------
    scene
        The scenario's name (for messages).
    start
        Start pose ``(x [m], y [m], θ [rad])``.
    goal
        Goal ``(x, y)`` [m].
    obstacles
        The obstacles at t = 0 (centres, radii, velocities): the known map.
    robot
        The robot spec's geometry and limits.
    controller
        The controller's gains and limits (the polar law's, Eq. 11-14).
    dt
        The control period [s].
    params
        The planner's parameters, validated as its declared type.
    """

    scene: str
    start: tuple[float, float, float]
    goal: tuple[float, float]
    obstacles: ObstacleView
    robot: RobotView
    controller: ControllerParams
    dt: float
    params: P

    @property
    def sizes(self) -> tuple[float, ...]:
        """Obstacle radius + robot footprint radius per obstacle [m]: the distance at
        which the robot touches each one."""
        footprint = self.robot.footprint_radius
        return tuple(r + footprint for r in self.obstacles.radii)

    @property
    def moving(self) -> bool:
        """True when some obstacle moves."""
        return any(v != (0.0, 0.0) for v in self.obstacles.velocities)


@dataclass(frozen=True)
class Offers:
    """What a planner offers besides driving the robot.

    Attributes
    ----------
    field
        It has a potential field to map (an ``evaluate(points, goal, centres)`` method:
        ``iapf field`` and ``evaluate``'s field maps).
    sizes
        It keeps the obstacles' and the robot's sizes clear (not only their centres).
    moving
        It accounts for moving obstacles (their velocities).
    needs_map
        It plans over the obstacles it is built with; under ``sensing: lidar`` it is
        built from the scans' map and rebuilt as the map grows.
    """

    field: bool = False
    sizes: bool = False
    moving: bool = False
    needs_map: bool = False

    def names(self) -> tuple[str, ...]:
        """The offers that are set, by name (``("field", "sizes")``, say)."""
        return tuple(f.name for f in fields(self) if getattr(self, f.name))


@dataclass(frozen=True)
class Style:
    """How figures draw a planner: a matplotlib colour and a legend label."""

    colour: str
    label: str


@dataclass(frozen=True)
class PlannerDeclaration(Generic[P]):
    """One planner, declared once next to its code.

    Attributes
    ----------
    name
        The planner's name on the command line and in run records (its planners
        have this ``name``).
    factory
        ``factory(context) -> planner``; ``context.params`` is of type ``params``.
    params
        The parameter type: a frozen, validated pydantic dataclass whose every field
        has a unit and a description (:func:`iapf.core.params.param`). Its defaults
        are the planner's parameters when the scenario gives none.
    output
        ``"force"`` (the loop follows the force with the polar law) or ``"command"``.
    offers
        What else it offers (:class:`Offers`).
    summary
        One sentence: what it is (the planners table of ``docs/plugins.md``).
    section
        The key of its parameters under the scenario's ``planners:`` and of its
        ``--sweep`` section; its name unless planners share one (``iapf-literal``
        reads ``iapf``'s).
    style
        Its colour and label in figures; None for the next colour of a cycle and
        its name.
    """

    name: str
    factory: Callable[[PlannerContext[P]], Planner]
    params: type[P]
    output: Output
    offers: Offers = field(default_factory=Offers)
    summary: str = ""
    section: str = ""
    style: Style | None = None

    def __post_init__(self) -> None:
        if not self.name or not isinstance(self.name, str):
            raise DeclarationError(f"a planner declaration needs a name, got {self.name!r}")
        if self.output not in ("force", "command"):
            raise DeclarationError(
                f"planner {self.name!r} declares output {self.output!r}; "
                "it must be 'force' or 'command'"
            )
        if not callable(self.factory):
            raise DeclarationError(f"planner {self.name!r} declares a factory that is not callable")
        if not hasattr(self.params, "__pydantic_fields__"):
            raise DeclarationError(
                f"planner {self.name!r} declares parameters {self.params!r}, which are not a "
                "pydantic dataclass (see iapf.core.params.param)"
            )
        if not getattr(getattr(self.params, "__dataclass_params__", None), "frozen", False):
            raise DeclarationError(
                f"planner {self.name!r} declares parameters {self.params.__name__}, which are "
                "not frozen (use @pydantic.dataclasses.dataclass(frozen=True, config=STRICT))"
            )
        missing = [
            name
            for name, info in self.params.__pydantic_fields__.items()  # type: ignore[attr-defined]
            if not isinstance(info.json_schema_extra, dict)
            or not info.json_schema_extra.get("unit")
            or not info.description
        ]
        if missing:
            raise DeclarationError(
                f"planner {self.name!r}: parameters {', '.join(missing)} of "
                f"{self.params.__name__} lack a unit or a description (declare each with "
                "iapf.core.params.param)"
            )
        if not self.section:
            object.__setattr__(self, "section", self.name)

    def build(self, context: PlannerContext[P]) -> Planner:
        """The factory's planner for ``context``."""
        return self.factory(context)
