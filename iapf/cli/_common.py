"""Messages shared by the subcommands of the jobs."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import TYPE_CHECKING, Protocol

if TYPE_CHECKING:
    from iapf.batch.export import Exported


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
