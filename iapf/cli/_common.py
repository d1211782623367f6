"""Argument types and messages shared by the subcommands."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, Protocol

if TYPE_CHECKING:
    from iapf.batch.export import Exported


def name_list(allowed: Sequence[str]) -> Callable[[str], tuple[str, ...]]:
    """An argparse type: comma-separated names, each one of ``allowed``."""

    def parse(text: str) -> tuple[str, ...]:
        names = tuple(n.strip() for n in text.split(",") if n.strip())
        unknown = [n for n in names if n not in allowed]
        if unknown or not names:
            raise argparse.ArgumentTypeError(
                f"unknown {', '.join(unknown) or 'empty list'}; choose from {', '.join(allowed)}"
            )
        return names

    return parse


def add_sensing(parser: Any) -> None:
    """``--sensing truth|lidar|truth,lidar``: what the planners see (both: side by side)."""
    from iapf.batch.spec import SENSINGS

    parser.add_argument(
        "--sensing",
        type=name_list(SENSINGS),
        default=("truth",),
        help="what the planners see: truth, lidar, or truth,lidar to run both side by side "
        "(default truth)",
    )


def add_force(parser: Any) -> None:
    """Add the ``--force`` flag of the jobs that write an output folder to ``parser``
    (an :class:`argparse.ArgumentParser` or one of its argument groups)."""
    parser.add_argument(
        "--force",
        action="store_true",
        help="replace another job's output in --out (removes only the files its manifest lists)",
    )


def interrupted(out: Path) -> int:
    """Say that an interrupted job keeps its finished runs in ``out``; exit status 130."""
    print(
        f"interrupted: finished runs are stored in {out}; run the same command again to resume",
        file=sys.stderr,
    )
    return 130


class StoreJobOutput(Protocol):
    """What a store-backed job returns that its command prints."""

    @property
    def markdown(self) -> Path: ...
    @property
    def exported(self) -> Exported: ...
    @property
    def written(self) -> tuple[Path, ...]: ...
    @property
    def manifest(self) -> Path: ...
    @property
    def index(self) -> Path: ...


def print_store_job(headline: str, done: StoreJobOutput) -> int:
    """Print a finished store job: ``headline`` to stderr, its Markdown table, every file
    written, the manifest and the page; exit status 0."""
    print(headline, file=sys.stderr)
    print(done.markdown.read_text(encoding="utf-8"), end="")
    for path in (done.exported.runs_csv, done.exported.summary_csv, *done.written):
        print(f"wrote {path}")
    print(f"wrote {done.manifest}")
    print(f"report: {done.index}")
    return 0
