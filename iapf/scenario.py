"""Scenarios as data: YAML files in ``scenarios/`` loaded into frozen, validated objects.

A scenario names the start pose, the goal, cylinder obstacles (centre, radius and a
constant velocity, zero for static ones), the robot, planner and controller
parameters, and the loop's timing. Unknown keys are errors with a "did you mean"
hint; NaN and inf are refused; start or goal inside an obstacle is refused, and so
are overlapping obstacles unless ``allow_overlap: true``.
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator
from pydantic.dataclasses import is_pydantic_dataclass

from iapf.assets import scenarios_dir
from iapf.config import PhysicsParams, SimulationParams
from iapf.control import ControllerParams
from iapf.errors import InputFileError
from iapf.planners import IapfParams, TapfParams
from iapf.robot import RobotSpec, load_robot_spec
from iapf.yamlio import load_yaml_mapping

_MODEL_CONFIG = ConfigDict(extra="forbid", allow_inf_nan=False, frozen=True)
Vec2 = tuple[float, float]


class Pose(BaseModel):
    """Start pose: position [m] and heading [rad]."""

    model_config = _MODEL_CONFIG
    x: float
    y: float
    theta: float = 0.0


class Goal(BaseModel):
    """Goal position [m]."""

    model_config = _MODEL_CONFIG
    x: float
    y: float


class Obstacle(BaseModel):
    """A vertical cylinder moving at constant velocity (zero for a static one).

    Position at time t [s] is ``centre + velocity * t`` [m].
    """

    model_config = _MODEL_CONFIG
    centre: Vec2 = Field(description="Centre at t = 0 [m]")
    radius: float = Field(gt=0, description="Radius [m]")
    velocity: Vec2 = Field((0.0, 0.0), description="Constant velocity [m/s]")

    @property
    def moving(self) -> bool:
        """True when the velocity is non-zero."""
        return self.velocity != (0.0, 0.0)

    def position(self, t: float) -> Vec2:
        """Centre at time ``t`` [s] -> [m]."""
        return (self.centre[0] + self.velocity[0] * t, self.centre[1] + self.velocity[1] * t)


class PlannerSettings(BaseModel):
    """Per-planner parameters; ``iapf`` and ``iapf-literal`` share ``iapf``."""

    model_config = _MODEL_CONFIG
    tapf: TapfParams = TapfParams()
    iapf: IapfParams = IapfParams()


class Scenario(BaseModel):
    """One validated scenario."""

    model_config = _MODEL_CONFIG
    name: str = Field(min_length=1)
    problem: str = ""
    description: str = ""
    start: Pose
    goal: Goal
    obstacles: tuple[Obstacle, ...] = ()
    allow_overlap: bool = False
    robot: RobotSpec = RobotSpec()
    planners: PlannerSettings = PlannerSettings()
    controller: ControllerParams = ControllerParams()
    simulation: SimulationParams = SimulationParams()
    physics: PhysicsParams = PhysicsParams()

    @field_validator("robot", mode="before")
    @classmethod
    def _robot_by_name(cls, value: Any) -> Any:
        return load_robot_spec(value) if isinstance(value, str) else value

    @model_validator(mode="after")
    def _check_geometry(self) -> Scenario:
        clearance = self.robot.footprint_radius
        for k, obs in enumerate(self.obstacles):
            for label, (px, py) in (("start", (self.start.x, self.start.y)), ("goal", (self.goal.x, self.goal.y))):
                gap = math.dist((px, py), obs.centre) - obs.radius - clearance
                if gap < 0:
                    raise ValueError(
                        f"{label} is inside obstacles[{k}] (robot footprint overlaps it by {-gap:.3g} m)"
                    )
        if not self.allow_overlap:
            for i, a in enumerate(self.obstacles):
                for j in range(i + 1, len(self.obstacles)):
                    b = self.obstacles[j]
                    if math.dist(a.centre, b.centre) < a.radius + b.radius:
                        raise ValueError(
                            f"obstacles[{i}] and obstacles[{j}] overlap "
                            "(set allow_overlap: true to permit it)"
                        )
        return self

    def obstacle_positions(self, t: float) -> list[Vec2]:
        """Every obstacle's centre at time ``t`` [s] -> [m]."""
        return [o.position(t) for o in self.obstacles]


def _allowed_keys(model: Any, loc: tuple[int | str, ...]) -> list[str]:
    """The field names accepted at ``loc`` inside ``model`` (for "did you mean")."""
    current: Any = model
    for part in loc:
        if isinstance(part, int):
            continue
        fields = _fields_of(current)
        if part not in fields:
            return sorted(fields)
        current = fields[part]
    return sorted(_fields_of(current))


def _fields_of(tp: Any) -> dict[str, Any]:
    if isinstance(tp, type) and issubclass(tp, BaseModel):
        return {name: _unwrap(f.annotation) for name, f in tp.model_fields.items()}
    if is_pydantic_dataclass(tp):
        return {name: _unwrap(f.annotation) for name, f in tp.__pydantic_fields__.items()}
    return {}


def _unwrap(annotation: Any) -> Any:
    args = getattr(annotation, "__args__", None)
    if args:  # tuple[Obstacle, ...] -> Obstacle
        for arg in args:
            if _fields_of(arg):
                return arg
    return annotation


def _describe(error: dict[str, Any]) -> tuple[str, str]:
    loc = tuple(error["loc"])
    field = ".".join(str(p) if isinstance(p, str) else f"[{p}]" for p in loc).replace(".[", "[")
    if error["type"] == "extra_forbidden":
        key = str(loc[-1])
        allowed = _allowed_keys(Scenario, loc[:-1])
        hint = difflib.get_close_matches(key, allowed, n=1)
        message = f"unknown key {key!r}" + (f"; did you mean {hint[0]!r}?" if hint else "")
        return field, message + (f" (allowed: {', '.join(allowed)})" if allowed else "")
    message = error["msg"]
    if error["type"] == "finite_number":
        message = "must be a finite number (NaN and inf are not allowed)"
    return field, message


def scenario_from_mapping(data: dict[str, Any], path: Path | str = "<mapping>") -> Scenario:
    """Validate a mapping into a :class:`Scenario`.

    Raises
    ------
    InputFileError
        Naming the file and the first offending field.
    """
    try:
        return Scenario.model_validate(data)
    except ValidationError as exc:
        field, message = _describe(exc.errors()[0])
        more = len(exc.errors()) - 1
        raise InputFileError(path, field, message + (f" (and {more} more)" if more else "")) from None
    except InputFileError:
        raise


def load_scenario(path: Path | str) -> Scenario:
    """Load and validate one scenario file (YAML)."""
    return scenario_from_mapping(load_yaml_mapping(path), path)


def resolve_scenario(name_or_path: str | Path) -> Scenario:
    """A scenario by bundled name (``EN1``) or by file path."""
    path = Path(name_or_path)
    if not path.suffix:
        path = scenarios_dir() / f"{path.name.lower()}.yaml"
    return load_scenario(path)


def bundled_scenarios() -> Iterator[Path]:
    """The bundled paper environments EN1-EN6, in order."""
    yield from sorted(scenarios_dir().glob("en[0-9]*.yaml"))
