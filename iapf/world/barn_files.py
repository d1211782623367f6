"""Reading BARN's files safely: ``world_K.world`` (SDF) and ``path_K.npy``.

- :func:`load_world` reads a world file into a :class:`BarnWorld` (the cylinders'
  centres from Gazebo's saved ``<state>``, radii from the models' collision geometry);
- :func:`load_path_cells` reads a path file (``allow_pickle=False``, validated).

Reading is safe: a world file must be a regular file under :data:`MAX_WORLD_BYTES`;
the XML is parsed by expat with a handler that refuses any document type declaration
(so no entity is ever defined, expanded or fetched: billion laughs and external
entities stop at ``<!DOCTYPE``), and parameter entities are never parsed. Every
refusal is an :class:`~iapf.core.errors.InputFileError`, one line naming the file and
the field.
"""

from __future__ import annotations

import math
import os
import stat
from collections.abc import Callable
from pathlib import Path
from typing import Any, Final
from xml.etree.ElementTree import Element, TreeBuilder
from xml.parsers import expat

import numpy as np
import numpy.typing as npt
from pydantic.dataclasses import dataclass

from iapf.core.errors import InputFileError
from iapf.core.params import STRICT, param
from iapf.world.scenario import COORD_LIMIT
from iapf.world.yamlio import read_text_capped

MAX_WORLD_BYTES: Final = 8 << 20
#: Largest path file accepted [bytes]; the shipped ones are about 1 kB.
MAX_PATH_BYTES: Final = 1 << 20
#: Size of one grid cell of ``path_K.npy`` [m]: twice the cylinder radius (run.py's
#: ``RADIUS * 2``).
CELL: Final = 0.15
#: Most obstacles one world may hold; the shipped ones hold 200-400 cylinders.
MAX_CYLINDERS: Final = 5_000


@dataclass(frozen=True, config=STRICT)
class Cylinder:
    """One static cylinder of a BARN world."""

    name: str = param("", "1", "Model name in the world file")
    x: float = param(0.0, "m", "Centre x, from the <state> section")
    y: float = param(0.0, "m", "Centre y, from the <state> section")
    radius: float = param(0.075, "m", "Radius, from the model's collision geometry", gt=0)


@dataclass(frozen=True, config=STRICT)
class BarnWorld:
    """The obstacles of one world file, in the order the ``<state>`` section lists them."""

    path: str = param("", "1", "The world file read")
    cylinders: tuple[Cylinder, ...] = param((), "1", "The static cylinders")


class _RefusedError(Exception):
    """Raised inside the expat handlers; turned into an InputFileError."""


def _refuse(what: str) -> Callable[..., Any]:
    def handler(*_: Any) -> Any:
        raise _RefusedError(what)

    return handler


def parse_xml(text: str, path: Path | str) -> Element:
    """Parse XML text into an element tree, refusing DTDs and entities (module docstring).

    Raises
    ------
    InputFileError
        A document type declaration, an entity, or text that is not well-formed XML.
    """
    builder = TreeBuilder()
    parser = expat.ParserCreate()
    parser.SetParamEntityParsing(expat.XML_PARAM_ENTITY_PARSING_NEVER)
    parser.StartDoctypeDeclHandler = _refuse("a document type declaration (<!DOCTYPE>)")
    parser.EntityDeclHandler = _refuse("an entity declaration")
    parser.ExternalEntityRefHandler = _refuse("an external entity reference")
    parser.SkippedEntityHandler = _refuse("an entity reference")
    parser.StartElementHandler = builder.start
    parser.EndElementHandler = builder.end
    parser.CharacterDataHandler = builder.data
    try:
        parser.Parse(text, True)
    except _RefusedError as exc:
        raise InputFileError(path, "", f"{exc} is not allowed in a world file") from None
    except expat.ExpatError as exc:
        raise InputFileError(
            path,
            "",
            f"not well-formed XML at line {exc.lineno}, column {exc.offset + 1}: "
            f"{expat.ErrorString(exc.code)}",
        ) from None
    root: Element = builder.close()
    return root


def load_world(path: Path | str) -> BarnWorld:
    """Read one ``world_K.world`` file: its cylinders' centres and radii.

    The centres come from the ``<state>`` section (Gazebo's saved state, which is
    where the worlds' authors left the obstacles); the radius from each model's
    ``link/collision/geometry/cylinder/radius``. Models whose collision is a plane
    (the ground) are skipped; any other shape is refused, not dropped.

    Raises
    ------
    InputFileError
        Unreadable, too large, not XML, hostile (module docstring), the root is not
        ``<sdf>``, no ``<world>`` or ``<state>``, a cylinder without a pose in the
        state or a radius, a pose that is not six finite numbers.
    """
    text = read_text_capped(path, MAX_WORLD_BYTES)
    root = parse_xml(text, path)
    if root.tag != "sdf":
        raise InputFileError(path, "", f"the root element is <{root.tag}>, not <sdf>")
    world = root.find("world")
    if world is None:
        raise InputFileError(path, "sdf", "no <world> element")
    state = world.find("state")
    if state is None:
        raise InputFileError(path, "sdf.world", "no <state> section (the obstacles' poses)")
    radii = _cylinder_radii(world, path)
    poses: dict[str, tuple[float, float]] = {}
    for model in state.findall("model"):
        name = model.get("name", "")
        if name not in radii:
            continue
        field = f"sdf.world.state.model[{name}].pose"
        pose = model.find("pose")
        if pose is None:
            raise InputFileError(path, field, "missing")
        poses[name] = _xy_of_pose(pose.text or "", path, field)
    missing = [name for name in radii if name not in poses]
    if missing:
        raise InputFileError(
            path, "sdf.world.state", f"no pose for the cylinder model {missing[0]!r}"
        )
    cylinders = tuple(
        Cylinder(name=name, x=x, y=y, radius=radii[name]) for name, (x, y) in poses.items()
    )
    return BarnWorld(path=str(path), cylinders=cylinders)


def _cylinder_radii(world: Element, path: Path | str) -> dict[str, float]:
    """Radius of every cylinder model defined in the world, by model name."""
    radii: dict[str, float] = {}
    for model in world.findall("model"):
        name = model.get("name", "")
        field = f"sdf.world.model[{name}]"
        for geometry in model.iterfind("link/collision/geometry"):
            shapes = [child.tag for child in geometry]
            if shapes == ["plane"]:
                continue
            if shapes != ["cylinder"]:
                raise InputFileError(
                    path, field, f"collision geometry {shapes} is not supported (only cylinders)"
                )
            radius = geometry.find("cylinder/radius")
            value = _number(radius.text if radius is not None else None, path, field + ".radius")
            if not 0 < value <= COORD_LIMIT:
                raise InputFileError(path, field + ".radius", f"{value:g} is not a radius")
            if name in radii:
                raise InputFileError(path, field, "more than one cylinder, or a duplicate name")
            radii[name] = value
        if len(radii) > MAX_CYLINDERS:
            raise InputFileError(path, "sdf.world", f"more than {MAX_CYLINDERS} cylinders")
    return radii


def _number(text: str | None, path: Path | str, field: str) -> float:
    try:
        value = float((text or "").strip())
    except ValueError:
        raise InputFileError(path, field, f"{text!r} is not a number") from None
    if not math.isfinite(value):
        raise InputFileError(path, field, f"{text!r} is not finite")
    return value


def _xy_of_pose(text: str, path: Path | str, field: str) -> tuple[float, float]:
    parts = text.split()
    if len(parts) != 6:
        raise InputFileError(path, field, f"{text.strip()!r} is not six numbers (x y z r p y)")
    x, y = (_number(part, path, field) for part in parts[:2])
    for part in parts[2:]:
        _number(part, path, field)
    if max(abs(x), abs(y)) > COORD_LIMIT:
        raise InputFileError(path, field, f"({x:g}, {y:g}) is beyond {COORD_LIMIT:g} m")
    return x, y


def load_path_cells(path: Path | str) -> npt.NDArray[np.float64]:
    """Read ``path_K.npy``: the optimal path's grid cells as an (n, 2) float array.

    Loaded with ``allow_pickle=False`` from a regular file under
    :data:`MAX_PATH_BYTES`; the array must be (n, 2) with n >= 1, of integers or
    floats, finite and within ``COORD_LIMIT / CELL`` cells.

    Raises
    ------
    InputFileError
        Naming the file, when any of that fails.
    """
    path = Path(path)
    try:
        info = os.stat(path)
        if not stat.S_ISREG(info.st_mode):
            raise InputFileError(path, "", "cannot read file (not a regular file)")
        if info.st_size > MAX_PATH_BYTES:
            raise InputFileError(path, "", f"file is larger than the {MAX_PATH_BYTES}-byte cap")
        with path.open("rb") as handle:
            loaded = np.load(handle, allow_pickle=False)
    except InputFileError:
        raise
    except OSError as exc:
        raise InputFileError(path, "", f"cannot read file ({exc.strerror or exc})") from None
    except (ValueError, EOFError) as exc:
        reason = " ".join(str(exc).split())
        raise InputFileError(path, "", f"not a .npy array ({reason})") from None
    if not isinstance(loaded, np.ndarray):
        raise InputFileError(path, "", "not a single .npy array (an .npz archive?)")
    if loaded.ndim != 2 or loaded.shape[1] != 2 or loaded.shape[0] < 1:
        raise InputFileError(path, "", f"shape {loaded.shape} is not (n, 2) with n >= 1")
    if loaded.dtype.kind not in "iuf":
        raise InputFileError(path, "", f"dtype {loaded.dtype} is not integer or float")
    cells = loaded.astype(np.float64)
    if not np.all(np.isfinite(cells)):
        raise InputFileError(path, "", "holds NaN or inf")
    if np.max(np.abs(cells)) > COORD_LIMIT / CELL:
        raise InputFileError(path, "", f"a cell index is beyond {COORD_LIMIT / CELL:g}")
    return cells
