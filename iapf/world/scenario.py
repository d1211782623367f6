"""Scenarios as data: YAML files in ``scenarios/`` loaded into frozen, validated objects.

A scenario names the start pose, the goal, cylinder obstacles (centre, radius and a
constant velocity, zero for static ones), the robot, planner and controller
parameters, and the loop's timing.

Validation (:func:`load_scenario`, :func:`scenario_from_mapping`) is strict, and
every refusal is an :class:`~iapf.core.errors.InputFileError` naming the file and the
dotted field (``obstacles[1].radius``):

- unknown keys, at any depth, with a "did you mean" hint and the allowed keys;
- wrong types: numbers must be numbers (``"0.5"`` and ``true`` are refused),
  booleans booleans, sections mappings, points two-element lists;
- NaN and inf; coordinates and radii beyond :data:`COORD_LIMIT`;
- radius, ``dt`` and the other parameters' own bounds (``> 0`` and so on);
- a run that could not end in reasonable time, and an obstacle fast enough to
  pass through the robot between two control steps (:mod:`iapf.world.bounds`);
- the start or the goal inside an obstacle at t = 0 (the robot's footprint radius
  counts: a start that touches an obstacle is a collision before the first step);
- obstacles overlapping at t = 0, unless ``allow_overlap: true``;
- an unknown robot name (``robot:`` takes a name in ``sim_assets/``, a path to a
  spec file relative to the scenario file, or a mapping of spec fields).

The physics rate (``physics.physics_dt`` dividing ``simulation.dt``) is checked
by the physics code, which is the only user of it.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from pathlib import Path
from typing import Annotated, Any, Final, Literal

from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    PrivateAttr,
    ValidationInfo,
    field_validator,
    model_validator,
)

from iapf.core.control import ControllerParams
from iapf.core.errors import FieldValueError, InputFileError
from iapf.core.planners import IapfParams, TapfParams
from iapf.world.assets import scenarios_dir
from iapf.world.bounds import check_obstacle_speeds, check_run_length
from iapf.world.caps import MAX_NAME_CHARS, MAX_OBSTACLES
from iapf.world.lidar import LidarParams
from iapf.world.motion import ObstacleMotion
from iapf.world.robot import RobotSpec, robot_from_reference
from iapf.world.scenario_validation import validate_strict
from iapf.world.settings import PhysicsParams, SimulationParams
from iapf.world.yamlio import load_yaml_mapping

#: Largest coordinate, radius or speed magnitude accepted [m or m/s]; beyond it the
#: field's squares overflow long before the robot could get anywhere.
COORD_LIMIT: Final = 1e6

_MODEL_CONFIG = ConfigDict(extra="forbid", allow_inf_nan=False, frozen=True)

Vec2 = tuple[float, float]
Coord = Annotated[float, Field(ge=-COORD_LIMIT, le=COORD_LIMIT)]
Point = tuple[Coord, Coord]


class Pose(BaseModel):
    """Start pose: position [m] and heading [rad]."""

    model_config = _MODEL_CONFIG
    x: Coord
    y: Coord
    theta: float = 0.0


class Goal(BaseModel):
    """Goal position [m]."""

    model_config = _MODEL_CONFIG
    x: Coord
    y: Coord


class Obstacle(BaseModel):
    """A vertical cylinder moving at constant velocity (zero for a static one).

    Where it is at time t is :mod:`iapf.world.motion`'s business
    (:attr:`Scenario.motion`).
    """

    model_config = _MODEL_CONFIG
    centre: Point = Field(description="Centre at t = 0 [m]")
    radius: float = Field(gt=0, le=COORD_LIMIT, description="Radius [m]")
    velocity: Point = Field((0.0, 0.0), description="Constant velocity [m/s]")

    @property
    def moving(self) -> bool:
        """True when the velocity is non-zero."""
        return self.velocity != (0.0, 0.0)


class PlannerSettings(BaseModel):
    """Per-planner parameters, one section per declared planner
    (:class:`iapf.core.declare.PlannerDeclaration`'s ``section``).

    The paper's two sections are typed here (``iapf`` and ``iapf-literal`` share
    ``iapf``) and always written out; any other section is kept as given, a mapping of
    parameter names to plain values, and validated as the declared parameter type of
    its planner when a run names it (:func:`iapf.sim.declared.section_params`).
    """

    model_config = ConfigDict(extra="allow", allow_inf_nan=False, frozen=True)
    tapf: TapfParams = TapfParams()
    iapf: IapfParams = IapfParams()

    @model_validator(mode="after")
    def _check_sections(self) -> PlannerSettings:
        for key, value in (self.model_extra or {}).items():
            if not isinstance(value, dict) or not all(isinstance(k, str) for k in value):
                raise FieldValueError(key, "must be a mapping of parameter names to values")
        return self

    def given(self, section: str) -> Any:
        """The section ``section`` as held: a parameter object (``tapf``, ``iapf``), a
        mapping as given, or None when the scenario has none."""
        if section in type(self).model_fields:
            return getattr(self, section)
        return (self.model_extra or {}).get(section)

    def sections(self) -> tuple[str, ...]:
        """The sections other than the paper's two, as given."""
        return tuple(self.model_extra or {})


class Scenario(BaseModel):
    """One validated scenario (see the module docstring for what is checked).

    Build one from a file with :func:`load_scenario`, or from plain data with
    :func:`scenario_from_mapping`: both validate strictly and raise
    :class:`~iapf.core.errors.InputFileError`. ``Scenario(...)`` and
    ``Scenario.model_validate`` run the same checks in pydantic's lax mode (``"0.5"``
    passes for a number) and raise ``pydantic.ValidationError``; they suit code
    that builds scenarios, not user input.
    """

    model_config = _MODEL_CONFIG
    name: str = Field(min_length=1, max_length=MAX_NAME_CHARS)
    problem: str = ""
    description: str = ""
    start: Pose
    goal: Goal
    obstacles: tuple[Obstacle, ...] = Field((), max_length=MAX_OBSTACLES)
    allow_overlap: bool = False
    robot: RobotSpec = RobotSpec()
    planners: PlannerSettings = PlannerSettings()
    controller: ControllerParams = ControllerParams()
    simulation: SimulationParams = SimulationParams()
    physics: PhysicsParams = PhysicsParams()
    #: What the planner is shown of the obstacles: the truth, or what the laser sees.
    sensing: Literal["truth", "lidar"] = "truth"
    lidar: LidarParams = LidarParams()
    _source: str | None = PrivateAttr(None)

    @property
    def source(self) -> str:
        """The file (or description) this scenario was read from; its name otherwise."""
        return self._source or self.name

    def __eq__(self, other: object) -> bool:
        """Equal content: where a scenario was read from (:attr:`source`) is no part of it."""
        if not isinstance(other, Scenario):
            return NotImplemented
        return self.__dict__ == other.__dict__

    def __hash__(self) -> int:
        """The hash of the fields' values (frozen: they never change)."""
        return hash(tuple(self.__dict__.values()))

    @field_validator("robot", mode="before")
    @classmethod
    def _robot_by_name(cls, value: Any, info: ValidationInfo) -> Any:
        if not isinstance(value, str):
            return value
        context = info.context or {}
        base = context.get("base_dir")
        try:
            return robot_from_reference(value, Path(base) if base is not None else Path.cwd())
        except InputFileError as exc:
            source = context.get("source")
            if source is None:
                raise
            note = f" (the robot spec named by {source}: robot)"
            raise InputFileError(exc.path, exc.field, exc.message + note) from None

    def _check_endpoints_clear(self) -> None:
        """The robot's outline clears every obstacle at the start (at the start heading)
        and can fit at the goal (a box's inscribed circle: the arrival heading is free)."""
        box = self.robot.footprint
        footprint = box.radius
        for label, (px, py) in (
            ("start", (self.start.x, self.start.y)),
            ("goal", (self.goal.x, self.goal.y)),
        ):
            for k, obs in enumerate(self.obstacles):
                if not box.is_box:
                    gap = math.dist((px, py), obs.centre) - obs.radius - footprint
                    outline = f"radius {footprint:g} m"
                elif label == "start":
                    gap = float(box.gaps(px, py, self.start.theta, [obs.centre], [obs.radius])[0])
                    outline = f"box {2 * box.half_length:g} x {2 * box.half_width:g} m"
                else:
                    gap = math.dist((px, py), obs.centre) - obs.radius - box.inscribed
                    outline = f"inscribed radius {box.inscribed:g} m"
                if gap < 0:
                    raise FieldValueError(
                        label,
                        f"({px:g}, {py:g}) is inside obstacles[{k}]: the robot's footprint "
                        f"({outline}) overlaps it by {-gap:.3g} m",
                    )

    @model_validator(mode="after")
    def _check_consistency(self) -> Scenario:
        check_run_length(self.simulation, self.physics)
        robot = self.robot
        top_speed = robot.motion(self.controller).v_max  # the controller's cap, the spec's
        check_obstacle_speeds(self.obstacles, robot.footprint_radius, top_speed, self.simulation.dt)
        self._check_endpoints_clear()
        if not self.allow_overlap:
            for j, b in enumerate(self.obstacles):
                for i in range(j):
                    a = self.obstacles[i]
                    if math.dist(a.centre, b.centre) < a.radius + b.radius:
                        raise FieldValueError(
                            f"obstacles[{j}]",
                            f"overlaps obstacles[{i}] (centres {math.dist(a.centre, b.centre):.3g}"
                            f" m apart, radii sum {a.radius + b.radius:.3g} m); set "
                            "allow_overlap: true to permit overlapping obstacles",
                        )
        return self

    @property
    def motion(self) -> ObstacleMotion:
        """The obstacles' motion model (:mod:`iapf.world.motion`), built anew each call."""
        return ObstacleMotion.of(
            [o.centre for o in self.obstacles],
            [o.velocity for o in self.obstacles],
            [o.radius for o in self.obstacles],
        )

    def obstacle_positions(self, t: float) -> list[Vec2]:
        """Every obstacle's centre at time ``t`` [s] -> [m]."""
        return list(self.motion.position_tuples(t))


def scenario_from_mapping(data: dict[str, Any], path: Path | str = "<mapping>") -> Scenario:
    """Validate a mapping of plain data into a :class:`Scenario`, strictly.

    Parameters
    ----------
    data
        The scenario, as read from YAML (lists stand for points).
    path
        The file it came from: named in errors, and the base for a relative
        ``robot:`` spec path.

    Raises
    ------
    InputFileError
        Naming the file and the offending field (an unknown key first, if any).
    """
    context = {"base_dir": Path(path).parent, "source": str(path)}
    scenario: Scenario = validate_strict(Scenario, data, path, context)
    scenario._source = str(path)
    return scenario


def load_scenario(path: Path | str) -> Scenario:
    """Load and validate one scenario file (YAML); see :func:`scenario_from_mapping`."""
    return scenario_from_mapping(load_yaml_mapping(path), path)


def resolve_scenario(name_or_path: str | Path) -> Scenario:
    """A scenario by file path, or by bundled name (``EN1``, case-insensitive).

    Raises
    ------
    InputFileError
        The file is invalid, or neither a file nor a bundled name.
    """
    path = Path(name_or_path)
    if path.exists() or path.suffix in {".yaml", ".yml"} or len(path.parts) != 1:
        return load_scenario(path)
    bundled = {p.stem.lower(): p for p in scenarios_dir().glob("*.yaml")}
    found = bundled.get(path.name.lower())
    if found is None:
        names = ", ".join(sorted(stem.upper() for stem in bundled))
        raise InputFileError(
            path, "", f"no such file, and not a bundled scenario name (bundled: {names})"
        )
    return load_scenario(found)


def bundled_scenarios() -> Iterator[Path]:
    """The bundled paper environments EN1-EN6, in order."""
    yield from sorted(scenarios_dir().glob("en[0-9]*.yaml"))
