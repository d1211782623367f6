"""Exceptions raised by the library (the CLI turns them into exit status 2)."""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path


class IapfError(Exception):
    """Base class of the package's own errors."""


class InputFileError(IapfError):
    """A scenario or spec file is unreadable or invalid.

    The string form is one line, ``"<path>: <field>: <message>"`` (or
    ``"<path>: <message>"`` when the whole file is at fault), which is what the CLI
    prints before exiting with status 2.

    Parameters
    ----------
    path
        The offending file.
    field
        Dotted location of the offending field, e.g. ``obstacles[1].radius``
        (``""`` for the whole file).
    message
        What is wrong.
    more
        Further problems of the same file, each ``"<field>: <message>"``: the one line
        counts them, and ``iapf -v`` prints them one a line.
    """

    def __init__(
        self, path: Path | str, field: str, message: str, more: tuple[str, ...] = ()
    ) -> None:
        self.path = Path(path)
        self.field = field
        self.message = " ".join(message.split())  # one line, whatever the source said
        self.more = tuple(" ".join(m.split()) for m in more)
        where = f"{self.path}: {field}: " if field else f"{self.path}: "
        n = len(self.more)
        suffix = f" (and {n} more problem{'s' if n > 1 else ''}; iapf -v lists them)" if n else ""
        super().__init__(where + self.message + suffix)

    def __reduce__(
        self,
    ) -> tuple[type[InputFileError], tuple[Path, str, str, tuple[str, ...]]]:
        # Keeps the constructor's arguments across pickling (process pools).
        return (type(self), (self.path, self.field, self.message, self.more))


class FieldValueError(ValueError):
    """A validator's refusal that knows which field it is about.

    Raised inside pydantic validators; the scenario loader turns it into an
    :class:`InputFileError` naming the file and ``field`` (joined to where the
    validator runs).

    Parameters
    ----------
    field
        Dotted field relative to where the validator runs (``""`` for that place).
    message
        What is wrong.
    """

    def __init__(self, field: str, message: str) -> None:
        super().__init__(message)
        self.field = field
        self.message = message


def format_field(loc: Iterable[str | int]) -> str:
    """Dotted field name of a location: ``("obstacles", 1, "radius")`` -> ``obstacles[1].radius``.

    Parameters
    ----------
    loc
        Keys (str) and list indices (int), outermost first.

    Returns
    -------
    str
        The dotted name; ``""`` for the empty location (the whole document).
    """
    out = ""
    for part in loc:
        if isinstance(part, int):
            out += f"[{part}]"
        else:
            out += f".{part}" if out else str(part)
    return out
