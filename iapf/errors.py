"""Exceptions raised by the library (the CLI turns them into exit status 2)."""

from __future__ import annotations

from pathlib import Path


class IapfError(Exception):
    """Base class of the package's own errors."""


class InputFileError(IapfError):
    """A scenario or spec file is unreadable or invalid.

    Parameters
    ----------
    path
        The offending file.
    field
        Dotted location of the offending field (``""`` for the whole file).
    message
        What is wrong.
    """

    def __init__(self, path: Path | str, field: str, message: str) -> None:
        self.path = Path(path)
        self.field = field
        self.message = message
        where = f"{self.path}: {field}: " if field else f"{self.path}: "
        super().__init__(where + message)
