"""A job as data: its name, its configuration, its options, how it runs and what it leaves.

Every command that writes an output folder (``run``, ``evaluate``, ``batch``,
``study``, ``envelope``, ``barn``) is one :class:`Job`, declared in its own module of
this package and listed in :mod:`iapf.jobs.catalog`:

- ``config``: the validated configuration (:mod:`iapf.jobs.config`), what decides
  the results and what the manifest records;
- ``options()``: the command-line options (:class:`Option`), made when the command
  line is (so a planner installed since is offered); an option that names a config
  field takes that field's default, help and type unless it states its own, so the
  command line and the configuration cannot drift apart;
- ``run(config, launch, progress)``: runs the job into ``launch.out`` (how to run it,
  which never changes a result: :class:`Launch`) and reports each finished run to
  ``progress`` (:class:`Progress`); it returns the job's result, whose files (the
  manifest and the page among them, :mod:`iapf.jobs.outputs`) are in ``launch.out``.

The command line (:mod:`iapf.cli`) is one adapter over these declarations; ``iapf
reproduce`` runs the same ``run`` with the configuration a manifest records.
"""

from __future__ import annotations

import argparse
import types
import typing
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Final, Generic, Protocol, TypeVar

from pydantic import BaseModel

if typing.TYPE_CHECKING:
    from iapf.batch.executors import ExecutorFactory
    from iapf.batch.runner import OnRecord
    from iapf.batch.spec import RunSpec
    from iapf.sim.record import RunRecord

C = TypeVar("C", bound=BaseModel)
R = TypeVar("R")


class Progress(Protocol):
    """Where a job reports its runs: how many there are, then each one as it ends."""

    def start(self, todo: int, skipped: int) -> None:
        """``todo`` runs to do, ``skipped`` already done by an earlier call."""

    def advance(self, *, failed: bool = False) -> None:
        """One more run finished (``failed``: it ended in an error or a fault)."""


class Silent:
    """A :class:`Progress` that shows nothing (a library call, ``iapf reproduce``)."""

    def start(self, todo: int, skipped: int) -> None:
        """Nothing to show."""

    def advance(self, *, failed: bool = False) -> None:
        """Nothing to show."""


@dataclass(frozen=True)
class Launch:
    """How a job is run, never what it computes: none of this is in its configuration.

    ``out`` is the output folder (None: the job's default, see :attr:`Job.default_out`);
    ``workers`` local processes (0: this one; None: the job's default), or a Dask
    ``scheduler`` waited for ``scheduler_timeout`` seconds; ``run_timeout`` the wall-clock
    limit of one run [s] (None: none); ``force`` replaces another job's output;
    ``retry_failed`` reruns runs a store holds as failed; ``gui`` opens the physics
    engine's window.
    """

    out: Path | None = None
    force: bool = False
    workers: int | None = None
    scheduler: str | None = None
    scheduler_timeout: float = 10.0
    run_timeout: float | None = None
    retry_failed: bool = False
    gui: bool = False

    def folder(self) -> Path:
        """The output folder (a job with a default one fills it in before running)."""
        assert self.out is not None, "the output folder is decided before the job runs"
        return self.out


class _FromField:
    """The marker of an :class:`Option` attribute taken from its config field."""

    def __repr__(self) -> str:
        return "FROM_FIELD"


#: An :class:`Option` attribute left to its config field (default, help, type).
FROM_FIELD: Final = _FromField()


@dataclass(frozen=True)
class Option:
    """One command-line option (or positional argument) of a job.

    ``flag`` is ``--name`` (an option) or ``name`` (a positional argument).
    ``field`` is the config field it sets (None: the option is not part of the
    configuration, e.g. ``--out`` or ``--workers``, see :class:`Launch`); ``to_config``
    turns the parsed value into the field's value (default: as parsed), and may return
    a mapping to fill part of a nested field (options sharing a field merge theirs).
    A parsed None sets nothing, so the field keeps its default.

    ``help``, ``default`` and ``type`` left at :data:`FROM_FIELD` are the field's
    description, default and a parser for its annotation (a ``bool`` field is a
    flag, a tuple of names a comma-separated list). ``group`` names the argument
    group of ``--help`` the option is listed in.
    """

    flag: str
    field: str | None = None
    help: str | _FromField | None = FROM_FIELD
    default: Any = FROM_FIELD
    type: Callable[[str], Any] | _FromField | None = FROM_FIELD
    action: str | None = None
    choices: Sequence[str] | None = None
    metavar: str | None = None
    required: bool = False
    group: str | None = None
    to_config: Callable[[Any], Any] | None = None

    @property
    def dest(self) -> str:
        """The attribute of the parsed arguments holding the option's value."""
        return self.flag.lstrip("-").replace("-", "_")


@dataclass(frozen=True)
class Job(Generic[C, R]):
    """One job: see the module's description.

    ``check(launch)`` refuses a bad :class:`Launch` before the configuration is built,
    ``check_data(data)`` the configuration data before it is validated (an error
    naming the option rather than the field);
    ``default_out(config)`` is the output folder when none is given; ``resumable``:
    an interrupted job keeps its finished runs and resumes them when run again.
    """

    name: str
    help: str
    config: type[C]
    options: Callable[[], tuple[Option, ...]]
    run: Callable[[C, Launch, Progress], R]
    description: str | None = None
    resumable: bool = True
    check: Callable[[Launch], None] | None = None
    check_data: Callable[[dict[str, Any]], None] | None = None
    default_out: Callable[[C], Path] | None = None

    def config_from(self, values: Mapping[str, Any]) -> dict[str, Any]:
        """The configuration data ``values`` (each option's parsed value by its
        :attr:`Option.dest`) describe: the fields the options set."""
        data: dict[str, Any] = {}
        for option in self.options():
            if option.field is None or values.get(option.dest) is None:
                continue
            value = values[option.dest]
            value = option.to_config(value) if option.to_config is not None else value
            if value is None:
                continue
            if isinstance(value, tuple):
                value = list(value)
            if isinstance(value, Mapping) and isinstance(data.get(option.field), dict):
                data[option.field].update(value)
            else:
                data[option.field] = dict(value) if isinstance(value, Mapping) else value
        return data


def field_default(config: type[BaseModel], field: str) -> Any:
    """The default of ``config``'s ``field`` (its factory called)."""
    return config.model_fields[field].get_default(call_default_factory=True)


def field_help(config: type[BaseModel], field: str) -> str | None:
    """The description of ``config``'s ``field``."""
    return config.model_fields[field].description


def field_parser(config: type[BaseModel], field: str) -> Callable[[str], Any] | None:
    """A parser of one option value for ``config``'s ``field`` (None: a flag, or text).

    ``int`` and ``float`` fields parse numbers, tuples comma-separated items; a
    ``bool`` field is a flag and takes no value.
    """
    annotation = config.model_fields[field].annotation
    origin = typing.get_origin(annotation)
    if origin in (typing.Union, types.UnionType):  # X | None: the X
        kinds = [a for a in typing.get_args(annotation) if a is not type(None)]
        annotation = kinds[0] if len(kinds) == 1 else str
        origin = typing.get_origin(annotation)
    if origin is tuple:
        item = typing.get_args(annotation)[0]
        parse = item if item in (int, float) else str
        return lambda text: tuple(parse(t.strip()) for t in text.split(",") if t.strip())
    if annotation is int:
        return int
    if annotation is float:
        return float
    return None


def names_of(allowed: Sequence[str]) -> Callable[[str], tuple[str, ...]]:
    """An option type: comma-separated names, each one of ``allowed``."""

    def parse(text: str) -> tuple[str, ...]:
        names = tuple(n.strip() for n in text.split(",") if n.strip())
        unknown = [n for n in names if n not in allowed]
        if unknown or not names:
            raise argparse.ArgumentTypeError(
                f"unknown {', '.join(unknown) or 'empty list'}; choose from {', '.join(allowed)}"
            )
        return names

    return parse


def absolute_if_exists(text: str | Path) -> str:
    """A file that exists as an absolute path (any folder can reproduce the job); a
    name (a bundled scenario) as given."""
    path = Path(text)
    return str(path.absolute()) if path.exists() else str(text)


def force_option(group: str | None = None) -> Option:
    """``--force``: the option of every job that writes an output folder."""
    return Option(
        "--force",
        action="store_true",
        help="replace another job's output in --out (removes only the files its manifest lists)",
        group=group,
    )


def quiet_option(group: str | None = None) -> Option:
    """``--quiet``: no progress bar."""
    return Option("--quiet", action="store_true", help="no progress bar", group=group)


def sensing_option(group: str | None = None) -> Option:
    """``--sensing truth|lidar|truth,lidar``: what the planners see (both: side by side)."""
    from iapf.batch.spec import SENSINGS

    return Option(
        "--sensing",
        field="sensing",
        type=names_of(SENSINGS),
        default=("truth",),
        help="what the planners see: truth, lidar, or truth,lidar to run both side by side "
        "(default truth)",
        group=group,
    )


def on_each_run(progress: Progress) -> OnRecord:
    """The ``on_record(spec, record)`` of the batch runner that reports to ``progress``."""

    def on_record(spec: RunSpec, record: RunRecord) -> None:
        progress.advance(failed=not record.done)

    return on_record


def executor_of(launch: Launch) -> ExecutorFactory:
    """The executor ``launch`` asks for: a local pool, this process, or a Dask cluster."""
    from iapf.batch.executors import make_factory

    return make_factory(
        launch.workers, launch.scheduler, launch.scheduler_timeout, launch.run_timeout
    )


def run_on_executor(
    job: Callable[..., R], config: BaseModel, launch: Launch, progress: Progress, **options: Any
) -> R:
    """``job(config, folder, factory, force=..., on_record=..., on_start=..., **options)``
    on the executor ``launch`` asks for (:func:`executor_of`), reporting each finished run
    to ``progress``; the executor is closed however the job ends."""
    factory = executor_of(launch)
    try:
        return job(
            config,
            launch.folder(),
            factory,
            force=launch.force,
            on_record=on_each_run(progress),
            on_start=progress.start,
            **options,
        )
    finally:
        factory.close()
