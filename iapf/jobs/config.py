"""Jobs as data: the validated configuration of ``run``, ``evaluate``, ``batch``,
``study`` and ``envelope``.

The command line builds one of these from its arguments and calls the job; the
manifest records it (:func:`job_record`), and ``iapf reproduce`` validates the
recorded one again (:func:`parse_job`) before calling the same job. A configuration
holds only what decides the results: never an output folder, an executor (worker
count, scheduler address) or a command-line option; unknown keys are refused.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any, Final, Literal, TypeVar

from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator

from iapf.batch.scenes import SceneConfig
from iapf.batch.spec import SENSINGS
from iapf.batch.study import StudyConfig
from iapf.core.errors import IapfError
from iapf.jobs.envelope_grid import AXES, ENVS, PLANNERS
from iapf.sim import registry
from iapf.sim.registry import planner_names, plant_names
from iapf.world.caps import (
    MAX_OBSTACLES,
    MAX_RANDOM_SCENES,
    MAX_SCENES_PER_COUNT,
    MAX_SEED,
    MAX_SWEEP_VALUES,
)
from iapf.world.scenario import bundled_scenarios

_CONFIG: Final = ConfigDict(frozen=True, extra="forbid", allow_inf_nan=False)

DEFAULT_PLANNERS: Final = registry.EVALUATE_PLANNERS
DEFAULT_PLANTS: Final = registry.ALL_PLANTS


class JobConfigError(IapfError):
    """A job configuration is invalid (one line naming the field)."""


def _known(
    names: tuple[str, ...], allowed: tuple[str, ...], what: str, *, at_least_one: bool = True
) -> tuple[str, ...]:
    unknown = [n for n in names if n not in allowed]
    if unknown:
        raise ValueError(f"unknown {what} {unknown[0]!r}; choose from {', '.join(allowed)}")
    if at_least_one and not names:
        raise ValueError(f"give at least one {what}")
    return names


def _sensings(value: tuple[str, ...]) -> tuple[str, ...]:
    names = _known(value, SENSINGS, "sensing")
    if len(set(names)) != len(names):
        raise ValueError(f"sensing {names!r} names one twice")
    return names


def _is_file(text: str) -> bool:
    try:
        return Path(text).is_file()
    except OSError:  # e.g. a name too long for a path
        return False


def _scene_names(names: tuple[str, ...]) -> tuple[str, ...]:
    """Bundled scene names (any case; returned upper case) or existing scenario files."""
    bundled = tuple(p.stem.upper() for p in bundled_scenarios())
    checked = []
    for name in names:
        if name.upper() in bundled:
            checked.append(name.upper())
        elif _is_file(name):
            checked.append(name)
        else:
            raise ValueError(
                f"unknown scene {name!r}; choose from {', '.join(bundled)} or give a scenario file"
            )
    if not checked:
        raise ValueError("give at least one scene")
    return tuple(checked)


class RunConfig(BaseModel):
    """One run: ``iapf run``."""

    model_config = _CONFIG
    kind: Literal["run"] = "run"
    scenario: str = Field(description="bundled name (EN1..EN6) or a scenario file")
    planner: str = Field("iapf", description="planner name")
    plant: str = Field("kinematic", description="plant name")
    animate: bool = Field(False, description="also write an animation of the run")
    sensing: Literal["truth", "lidar"] | None = Field(
        None, description="what the planner sees, in place of the scenario's sensing"
    )

    @field_validator("planner")
    @classmethod
    def _planner(cls, value: str) -> str:
        return _known((value,), planner_names(), "planner")[0]

    @field_validator("plant")
    @classmethod
    def _plant(cls, value: str) -> str:
        return _known((value,), plant_names(), "plant")[0]


class _PlannersAndPlants(BaseModel):
    """A job over named planners and plants: both lists are checked against the
    registries (subclasses declare the two fields)."""

    @field_validator("planners", check_fields=False)
    @classmethod
    def _planners(cls, value: tuple[str, ...]) -> tuple[str, ...]:
        names = _known(value, planner_names(), "planner")
        for name in names:  # a broken or clashing plug-in is refused before any run
            registry.declaration(name)
        return names

    @field_validator("plants", check_fields=False)
    @classmethod
    def _plants(cls, value: tuple[str, ...]) -> tuple[str, ...]:
        names = _known(value, plant_names(), "plant")
        for name in names:  # a clashing name is refused (the engine is imported later)
            registry.PLANTS.require(name)
        return names


class _Sensings(BaseModel):
    """A job that runs its runs under one sensing or more (``truth``, ``lidar``)."""

    sensing: tuple[str, ...] = Field(
        ("truth",), description="what the planners see (truth, lidar, or both: side by side)"
    )

    @field_validator("sensing")
    @classmethod
    def _sensing(cls, value: tuple[str, ...]) -> tuple[str, ...]:
        return _sensings(value)


class EvaluateConfig(_PlannersAndPlants):
    """Every scenario × planner × plant with tables and figures: ``iapf evaluate``."""

    model_config = _CONFIG
    kind: Literal["evaluate"] = "evaluate"
    scenarios: tuple[str, ...] = Field((), description="scenario files; empty: EN1-EN6")
    planners: tuple[str, ...] = Field(DEFAULT_PLANNERS, description="planner names")
    plants: tuple[str, ...] = Field(DEFAULT_PLANTS, description="plant names")
    figures: bool = Field(True, description="write the figures")
    animate: bool = Field(False, description="also write animations")


class BatchConfig(_PlannersAndPlants, _Sensings):
    """Many runs into a resumable store: ``iapf batch``."""

    model_config = _CONFIG
    kind: Literal["batch"] = "batch"
    scenario_dirs: tuple[str, ...] = Field((), description="folders of scenario files")
    random: int = Field(0, ge=0, le=MAX_RANDOM_SCENES, description="number of random scenes")
    seed: int = Field(0, ge=0, le=MAX_SEED, description="seed of the random scenes")
    scene: SceneConfig = Field(default_factory=SceneConfig, description="random-scene settings")
    sweep: tuple[str, ...] = Field(
        (), max_length=MAX_SWEEP_VALUES, description="parameter axes, NAME=V1,V2,..."
    )
    planners: tuple[str, ...] = Field(registry.PAPER_PLANNERS, description="planner names")
    plants: tuple[str, ...] = Field(registry.PAIR_PLANTS, description="plant names")
    figures: bool = Field(True, description="write the figures")


class StudyJobConfig(_PlannersAndPlants, _Sensings):
    """The robustness study on random solvable scenes: ``iapf study``.

    The other scene settings (radii, moving obstacles, time limit) are those of
    :class:`iapf.batch.study.StudyConfig`.
    """

    model_config = _CONFIG
    kind: Literal["study"] = "study"
    seed: int = Field(
        StudyConfig().seed, ge=0, le=MAX_SEED, description="scenes of c obstacles: seed + c"
    )
    scenes_per_count: int = Field(
        StudyConfig().scenes_per_count,
        ge=1,
        le=MAX_SCENES_PER_COUNT,
        description="scenes per obstacle count",
    )
    max_obstacles: int = Field(
        StudyConfig().max_obstacles,
        ge=1,
        le=MAX_OBSTACLES,
        description="most obstacles (inclusive)",
    )
    planners: tuple[str, ...] = Field(default_factory=planner_names, description="planner names")
    plants: tuple[str, ...] = Field(registry.PAIR_PLANTS, description="plant names")


class EnvelopeConfig(BaseModel):
    """The validation envelope, one setting moved at a time: ``iapf envelope``.

    The swept values of each axis are :data:`iapf.jobs.envelope_grid.AXES`; every
    setting runs on the kinematic, the Bullet and the MuJoCo plant.
    """

    model_config = _CONFIG
    kind: Literal["envelope"] = "envelope"
    envs: tuple[str, ...] = Field(ENVS, description="bundled scene names or scenario files")
    planners: tuple[str, ...] = Field(PLANNERS, description="planner names")
    axes: tuple[str, ...] = Field(tuple(AXES), description="axes swept; empty: the default only")
    sensing: Literal["truth", "lidar"] = Field(
        "truth", description="what the planners see: the true obstacles, or the laser's"
    )

    @field_validator("envs")
    @classmethod
    def _envs(cls, value: tuple[str, ...]) -> tuple[str, ...]:
        return _scene_names(value)

    @field_validator("planners")
    @classmethod
    def _planners(cls, value: tuple[str, ...]) -> tuple[str, ...]:
        return _known(value, PLANNERS, "planner")

    @field_validator("axes")
    @classmethod
    def _axes(cls, value: tuple[str, ...]) -> tuple[str, ...]:
        return _known(value, tuple(AXES), "axis", at_least_one=False)


class BarnConfig(_PlannersAndPlants):
    """BARN worlds of a folder, every planner on every plant: ``iapf barn``.

    The folder is an input (its files are hashed into the manifest through the
    scenarios); ``worlds`` and ``sample``/``seed`` pick among the worlds it holds
    (:func:`iapf.batch.barn.select_worlds`).
    """

    model_config = _CONFIG
    kind: Literal["barn"] = "barn"
    folder: str = Field(description="BARN folder (world_K.world, path_files/path_K.npy)")
    worlds: str = Field("", description="world numbers, e.g. 0-299 or 0,2,10-20; empty: all")
    sample: int = Field(0, ge=0, description="uniform sample of this many worlds; 0: all")
    seed: int = Field(0, ge=0, description="seed of the sample")
    robot: str = Field("jackal", description="robot spec name or file")
    planners: tuple[str, ...] = Field(("dwa", "iapf", "iapf-robust"), description="planner names")
    plants: tuple[str, ...] = Field(DEFAULT_PLANTS, description="plant names")
    figures: bool = Field(True, description="write the figure")
    animate: int = Field(0, ge=0, le=20, description="animate this many worst worlds")
    sensing: Literal["truth", "lidar"] = Field(
        "truth", description="what the planners see: the true cylinders, or the laser's"
    )


JobConfig = RunConfig | EvaluateConfig | BatchConfig | StudyJobConfig | EnvelopeConfig | BarnConfig
#: The configuration class of each job kind.
JOB_KINDS: Final[Mapping[str, type[BaseModel]]] = {
    "run": RunConfig,
    "evaluate": EvaluateConfig,
    "batch": BatchConfig,
    "study": StudyJobConfig,
    "envelope": EnvelopeConfig,
    "barn": BarnConfig,
}


def one_line(exc: ValidationError, where: str = "") -> str:
    """The first error of a pydantic validation as one line: ``where.field: message``."""
    first = exc.errors(include_url=False)[0]
    loc = ".".join(str(p) for p in first["loc"])
    field = ".".join(p for p in (where, loc) if p)
    message = str(first["msg"]).removeprefix("Value error, ")
    if first["type"] in ("extra_forbidden", "unexpected_keyword_argument"):
        message = "unknown key (not part of the job's configuration)"
    more = len(exc.errors()) - 1
    tail = f" (and {more} more)" if more else ""
    return f"{field or 'config'}: {message}{tail}"


M = TypeVar("M", bound=BaseModel)


def validated(cls: type[M], data: Mapping[str, Any], where: str = "") -> M:
    """``data`` validated as a ``cls``.

    Raises
    ------
    JobConfigError
        An unknown key or a bad value (one line, naming the field).
    """
    try:
        return cls.model_validate(dict(data))
    except ValidationError as exc:
        raise JobConfigError(one_line(exc, where)) from None


def make_config(kind: str, data: Mapping[str, Any], where: str = "") -> JobConfig:
    """Validate ``data`` as the configuration of job ``kind``.

    Raises
    ------
    JobConfigError
        An unknown kind, an unknown key or a bad value (one line, naming the field).
    """
    cls = JOB_KINDS.get(kind)
    if cls is None:
        raise JobConfigError(f"{where or 'job'}: unknown job kind {kind!r}")
    config = validated(cls, {"kind": kind, **data}, where)
    assert isinstance(config, JobConfig)
    return config


def job_record(config: JobConfig) -> dict[str, Any]:
    """What a manifest records of a job: ``{"kind": ..., "config": {...}}`` in JSON types."""
    data = config.model_dump(mode="json")
    kind = data.pop("kind")
    return {"kind": kind, "config": data}


def parse_job(record: Any, where: str = "job") -> JobConfig:
    """The configuration a manifest's ``job`` records, validated again.

    Raises
    ------
    JobConfigError
        ``record`` is not ``{"kind": str, "config": {...}}``, or the configuration is
        invalid or holds an unknown key.
    """
    if not isinstance(record, dict) or set(record) != {"kind", "config"}:
        raise JobConfigError(f"{where}: must hold exactly 'kind' and 'config'")
    kind, data = record["kind"], record["config"]
    if not isinstance(kind, str) or not isinstance(data, dict):
        raise JobConfigError(f"{where}: 'kind' must be a string and 'config' an object")
    if "kind" in data:
        raise JobConfigError(f"{where}.config.kind: unknown key (the kind is {where}.kind)")
    return make_config(kind, data, f"{where}.config")
