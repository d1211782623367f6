"""Safe YAML reading: size cap, no aliases, mapping at the top."""

from __future__ import annotations

from pathlib import Path
from typing import Any, Final

import yaml

from iapf.errors import InputFileError

#: Largest input file accepted [bytes]; scenario files are a few hundred bytes.
MAX_YAML_BYTES: Final = 1 << 20


def load_yaml_mapping(path: Path | str) -> dict[str, Any]:
    """Read ``path`` as a YAML mapping, safely.

    Aliases and anchors are refused outright, which rules out "billion laughs"
    alias bombs; only plain YAML types are constructed (``yaml.SafeLoader``).

    Raises
    ------
    InputFileError
        The file is missing, too large, not YAML, uses aliases, or is not a mapping.
    """
    path = Path(path)
    try:
        size = path.stat().st_size
    except OSError as exc:
        raise InputFileError(path, "", f"cannot read file ({exc.strerror})") from None
    if size > MAX_YAML_BYTES:
        raise InputFileError(path, "", f"file is {size} bytes, over the {MAX_YAML_BYTES} cap")
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError:
        raise InputFileError(path, "", "file is not UTF-8 text") from None
    return parse_yaml_mapping(text, path)


def parse_yaml_mapping(text: str, path: Path | str = "<string>") -> dict[str, Any]:
    """Parse YAML text as a mapping; see :func:`load_yaml_mapping`."""
    try:
        for event in yaml.parse(text, Loader=yaml.SafeLoader):
            if isinstance(event, yaml.AliasEvent) or getattr(event, "anchor", None):
                raise InputFileError(path, "", "YAML anchors and aliases are not allowed")
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        problem = getattr(exc, "problem", None) or str(exc)
        raise InputFileError(path, "", f"not valid YAML{where}: {problem}") from None
    if not isinstance(data, dict):
        kind = "empty" if data is None else type(data).__name__
        raise InputFileError(path, "", f"top level must be a mapping, got {kind}")
    return data
