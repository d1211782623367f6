"""The one adapter from a job (:class:`iapf.jobs.protocol.Job`) to its subcommand.

A subcommand module declares a :class:`Command`: the job's name, how to print its
result (``show``) and, rarely, a step before the run (``before``). Everything else
is the same for every job and done here once:

- the sub-parser's options, from the job's :class:`~iapf.jobs.protocol.Option`
  declarations (an option naming a config field takes that field's default, help and
  type unless it states its own);
- the arguments into the configuration (:func:`config_from_args`) and the
  :class:`~iapf.jobs.protocol.Launch`;
- the progress bar (``--quiet``: none) and Ctrl-C: a resumable job says where its
  finished runs are kept, exit status 130 (any other job is interrupted by
  :func:`iapf.cli.main`, also 130);
- errors become exit status 2 with one line in :func:`iapf.cli.main`.
"""

from __future__ import annotations

import argparse
import dataclasses
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from pydantic import BaseModel

from iapf.cli._common import interrupted
from iapf.cli._progress import JobBar
from iapf.jobs.catalog import JOBS
from iapf.jobs.config import validated
from iapf.jobs.protocol import (
    FROM_FIELD,
    Job,
    Launch,
    Option,
    field_default,
    field_help,
    field_parser,
)

_LAUNCH = frozenset(f.name for f in dataclasses.fields(Launch))


def _field(job: Job[Any, Any], option: Option) -> str | None:
    return option.field if option.field in job.config.model_fields else None


def option_arguments(job: Job[Any, Any], option: Option) -> tuple[list[str], dict[str, Any]]:
    """The ``add_argument`` call of ``option``: its names and keywords."""
    field = _field(job, option)
    kwargs: dict[str, Any] = {}
    action = option.action
    if action is None and field is not None and job.config.model_fields[field].annotation is bool:
        action = "store_true"
    if action is not None:
        kwargs["action"] = action
    if action != "store_true":
        kind = option.type
        if kind is FROM_FIELD:
            kind = field_parser(job.config, field) if field is not None else None
        if kind is not None:
            kwargs["type"] = kind
    positional = not option.flag.startswith("-")
    if not positional:
        default = option.default
        if default is FROM_FIELD:
            default = field_default(job.config, field) if field is not None else None
            if action == "store_true":
                default = bool(default)
        kwargs["default"] = default
        if option.required:
            kwargs["required"] = True
    text = option.help
    if text is FROM_FIELD:
        text = field_help(job.config, field) if field is not None else None
    if text is not None:
        kwargs["help"] = text
    if option.choices is not None:
        kwargs["choices"] = option.choices
    if option.metavar is not None:
        kwargs["metavar"] = option.metavar
    return [option.flag], kwargs


def add_options(parser: argparse.ArgumentParser, job: Job[Any, Any]) -> None:
    """Add every option of ``job`` to ``parser``, each in its argument group."""
    groups: dict[str, Any] = {}
    for option in job.options():
        target: Any = parser
        if option.group is not None:
            if option.group not in groups:
                groups[option.group] = parser.add_argument_group(option.group)
            target = groups[option.group]
        names, kwargs = option_arguments(job, option)
        target.add_argument(*names, **kwargs)


def config_from_args(job: Job[Any, Any], args: argparse.Namespace) -> BaseModel:
    """The configuration of ``job`` the arguments describe (validated: one line naming
    the field, or the option, when not)."""
    data = job.config_from(vars(args))
    if job.check_data is not None:
        job.check_data(data)
    config: BaseModel = validated(job.config, data)
    return config


def launch_from_args(args: argparse.Namespace) -> Launch:
    """How the arguments ask to run the job (output folder, executor, ...)."""
    return Launch(**{k: v for k, v in vars(args).items() if k in _LAUNCH})


@dataclass(frozen=True)
class Command:
    """The subcommand of job ``job`` (a name of :data:`iapf.jobs.catalog.JOBS`).

    ``show(args, result)`` prints the finished job and returns the exit status;
    ``before(args, config)``, if given, runs first and may end the command with its
    own exit status (not None). ``description`` is the ``--help`` text above the
    options (default: the job's).
    """

    job: str
    show: Callable[[argparse.Namespace, Any], int]
    description: str | None = None
    before: Callable[[argparse.Namespace, Any], int | None] | None = None

    def register(self, sub: Any) -> None:
        """Add the subcommand to ``sub`` (the top-level parser's subparsers)."""
        job = JOBS[self.job]
        parser: argparse.ArgumentParser = sub.add_parser(
            job.name, help=job.help, description=self.description or job.description
        )
        add_options(parser, job)
        parser.set_defaults(func=self.main)

    def main(self, args: argparse.Namespace) -> int:
        """Run the job the arguments describe and print it; the exit status."""
        job = JOBS[self.job]
        launch = launch_from_args(args)
        if job.check is not None:
            job.check(launch)
        config = config_from_args(job, args)
        if launch.out is None and job.default_out is not None:
            launch = dataclasses.replace(launch, out=job.default_out(config))
        if self.before is not None:
            status = self.before(args, config)
            if status is not None:
                return status
        try:
            with JobBar(job.name, quiet=bool(getattr(args, "quiet", False))) as bar:
                result = job.run(config, launch, bar)
        except KeyboardInterrupt:
            if not job.resumable or launch.out is None:
                raise
            return interrupted(launch.out)
        return self.show(args, result)
