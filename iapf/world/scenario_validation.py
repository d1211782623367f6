"""Strict validation of plain data (read from YAML) into models, with one-line errors.

Every refusal is an :class:`~iapf.core.errors.InputFileError` naming the file and the
dotted field (``obstacles[1].radius``): unknown keys with a "did you mean" hint and the
allowed keys, wrong types (``"0.5"`` and ``true`` are not numbers), NaN and inf, and
the models' own bounds. Used for scenarios (:mod:`iapf.world.scenario`) and robot
specs (:mod:`iapf.world.robot`).
"""

from __future__ import annotations

import difflib
from dataclasses import asdict
from pathlib import Path
from typing import Any, Final

from pydantic import BaseModel, TypeAdapter, ValidationError
from pydantic.dataclasses import is_pydantic_dataclass
from pydantic_core import PydanticSerializationError, to_json

from iapf.core.errors import FieldValueError, InputFileError, format_field

_UNKNOWN_KEY_TYPES: Final = frozenset({"extra_forbidden", "unexpected_keyword_argument"})
_POINT_FIELDS: Final = frozenset({"centre", "velocity"})


def validate_strict(target: type, data: Any, path: Path | str, context: dict[str, Any]) -> Any:
    """Strictly validate plain ``data`` as ``target`` (a model or pydantic dataclass).

    The data goes through JSON, where strict mode still lets a list stand for a
    tuple and a mapping for a dataclass, while refusing ``"0.5"`` for a number or
    ``true`` for a radius.
    """
    try:
        blob = to_json(data, inf_nan_mode="constants", fallback=_plain_fallback)
    except PydanticSerializationError as exc:
        raise InputFileError(path, "", f"not plain data ({exc})") from None
    try:
        return TypeAdapter(target).validate_json(blob, strict=True, context=context)
    except ValidationError as exc:
        errors = sorted(
            exc.errors(include_url=False), key=lambda e: e["type"] not in _UNKNOWN_KEY_TYPES
        )
        field, message = _describe(errors[0], target)
        more = tuple(": ".join(p for p in _describe(e, target) if p) for e in errors[1:])
        raise InputFileError(path, field, message, more) from None


def _plain_fallback(value: Any) -> Any:
    """NumPy scalars and arrays, and dataclass instances, as plain data."""
    if hasattr(value, "tolist"):
        return value.tolist()
    if is_pydantic_dataclass(type(value)):
        return asdict(value)
    raise TypeError(f"{type(value).__name__} is not plain data")


def _describe(error: Any, target: type) -> tuple[str, str]:
    """The dotted field and a one-line message for one pydantic error."""
    loc = tuple(error["loc"])
    field = format_field(loc)
    kind = error["type"]
    if kind in _UNKNOWN_KEY_TYPES:
        key = str(loc[-1])
        allowed = allowed_keys(target, loc[:-1])
        hint = difflib.get_close_matches(key, allowed, n=1)
        message = f"unknown key {key!r}" + (f"; did you mean {hint[0]!r}?" if hint else "")
        return field, message + (f" (allowed: {', '.join(allowed)})" if allowed else "")
    ctx = error.get("ctx") or {}
    cause = ctx.get("error")
    if isinstance(cause, FieldValueError):
        extra = cause.field
        joined = f"{field}.{extra}" if field and extra else field or extra
        return joined, cause.message
    if kind == "finite_number":
        message = "must be a finite number (NaN and inf are not allowed)"
    elif kind == "missing" and loc and isinstance(loc[-1], int):
        return format_field(loc[:-1]), f"must be a list of 2 numbers (item [{loc[-1]}] is missing)"
    elif kind == "missing":
        message = "required field is missing"
    elif kind in {"too_long", "too_short"}:
        size = (ctx.get("max_length") if kind == "too_long" else ctx.get("min_length")) or 0
        got = ctx.get("actual_length")
        noun = "item" if size == 1 else "items"
        message = f"must have {'at most' if kind == 'too_long' else 'at least'} {size} {noun}"
        message += f" (got {got})" if got is not None else ""
        return field, message
    else:
        message = str(error["msg"]).removeprefix("Value error, ")
        message = message.replace("Input should be", "must be")
        message = message.replace("String should have", "must have")
        message = message.replace("a valid dictionary", "a mapping")
        message = message.replace("an object", "a mapping")
        message = message.replace("a valid array", "a list").replace("a valid tuple", "a list")
        if loc and loc[-1] in _POINT_FIELDS and message == "must be a list":
            message = "must be a list of 2 numbers, [x, y]"
        elif loc == ("robot",) and message == "must be a mapping":
            message = "must be a robot name (a spec in sim_assets/), a .yaml path, or a mapping"
    value = error.get("input")
    if kind != "missing" and (value is None or isinstance(value, str | int | float | bool)):
        shown = repr(value)
        if len(shown) > 40:  # one line stays readable: a 400-digit integer is not shown
            shown = "a long string" if isinstance(value, str) else f"a {len(shown)}-digit number"
        message += f" (got {shown})"
    return field, message


def allowed_keys(model: Any, loc: tuple[int | str, ...]) -> list[str]:
    """The field names accepted at ``loc`` inside ``model``, for "did you mean".

    Parameters
    ----------
    model
        A pydantic model or pydantic dataclass.
    loc
        Location of the mapping (list indices are skipped).
    """
    current: Any = model
    for part in loc:
        if isinstance(part, int):
            continue
        fields = _fields_of(current)
        if part not in fields:
            return []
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
