"""BARN worlds as scenarios: the SDF importer, the optimal path, and the challenge's task.

BARN (Benchmark for Autonomous Robot Navigation; Perille et al., SSRR 2020, the ICRA
BARN Challenge) ships 300 Gazebo worlds of static 0.075 m cylinders, as the
repository ``Daffan/the-barn-challenge`` (MIT licence) lays them out::

    DIR/world_K.world            SDF 1.6; the obstacles' poses in its <state> section
    DIR/path_files/path_K.npy    the grid path of world K, (column, row) cells of 0.15 m

The API:

- :func:`load_world` reads ``world_K.world`` into a :class:`BarnWorld` (the cylinders'
  centres from Gazebo's saved ``<state>``, radii from the models' collision geometry);
- :func:`load_path_cells` reads ``path_K.npy`` (``allow_pickle=False``, validated);
- :func:`optimal_path_length` is the length L of the challenge's ``run.py``;
- :func:`barn_mapping` and :func:`barn_scenario` build world K's scenario for a robot
  (plain data, which is also what ``iapf barn --export`` writes, then validated);
- :func:`world_indices` lists the worlds a folder holds, :func:`path_clearance` is the
  difficulty measure the report plots against.

Reading is safe: the file must be a regular file under :data:`MAX_WORLD_BYTES`; the XML
is parsed by expat with a handler that refuses any document type declaration (so no
entity is ever defined, expanded or fetched: billion laughs and external entities
stop at ``<!DOCTYPE``), and parameter entities are never parsed. Every refusal is an
:class:`~iapf.core.errors.InputFileError`, one line naming the file and the field.
"""

from __future__ import annotations

import math
import os
import re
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
from iapf.world.robot import load_robot_spec
from iapf.world.scenario import COORD_LIMIT, Scenario, scenario_from_mapping
from iapf.world.yamlio import read_text_capped

#: Largest world file accepted [bytes]; the shipped worlds are 0.4-0.8 MB.
MAX_WORLD_BYTES: Final = 8 << 20
#: Largest path file accepted [bytes]; the shipped ones are about 1 kB.
MAX_PATH_BYTES: Final = 1 << 20
#: Size of one grid cell of ``path_K.npy`` [m]: twice the cylinder radius (run.py's
#: ``RADIUS * 2``).
CELL: Final = 0.15
#: Most obstacles one world may hold; the shipped ones hold 200-400 cylinders.
MAX_CYLINDERS: Final = 5_000

_WORLD_FILE: Final = re.compile(r"world_(\d+)\.world")


@dataclass(frozen=True, config=STRICT)
class BarnTask:
    """The navigation task of every BARN world, as the challenge's ``run.py`` sets it.

    Source: ``Daffan/the-barn-challenge`` (commit bf5a226), ``run.py``: ``INIT_POSITION
    = [-2.25, 3, 1.57]``, ``GOAL_POSITION = [0, 10]`` (relative to the start), success
    when the distance to the goal is at most 1 m, the run cut at 100 s; the optimal
    time is the path length over the Jackal's 2 m/s.
    """

    start_x: float = param(-2.25, "m", "Start position x (run.py INIT_POSITION[0])")
    start_y: float = param(3.0, "m", "Start position y (run.py INIT_POSITION[1])")
    start_theta: float = param(1.57, "rad", "Start heading (run.py INIT_POSITION[2])")
    goal_x: float = param(-2.25, "m", "Goal x: start x + GOAL_POSITION[0] (run.py)")
    goal_y: float = param(13.0, "m", "Goal y: start y + GOAL_POSITION[1] = 10 m ahead (run.py)")
    success_radius: float = param(1.0, "m", "Success within this distance of the goal", gt=0)
    time_limit: float = param(100.0, "s", "A run is cut at this time (run.py)", gt=0)
    optimal_speed: float = param(
        2.0, "m/s", "Speed of the optimal time T = L / speed (the Jackal's top speed)", gt=0
    )


#: The one task every world shares.
TASK: Final = BarnTask()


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


def path_to_world(cells: npt.ArrayLike) -> npt.NDArray[np.float64]:
    """Grid cells -> world coordinates [m], as run.py's ``path_coord_to_gazebo_coord``.

    ``x = c * 0.15 - 0.075 - 30 * 0.15``, ``y = r * 0.15 + 0.075 + 5``.
    """
    grid = np.asarray(cells, dtype=np.float64).reshape(-1, 2)
    radius = CELL / 2
    shift = np.array([-radius - 30 * CELL, radius + 5.0])
    out: npt.NDArray[np.float64] = grid * CELL + shift
    return out


def optimal_path_length(cells: npt.ArrayLike, task: BarnTask = TASK) -> float:
    """The optimal path length L [m] of run.py: start, the path's cells, goal, summed.

    Each cell is converted by :func:`path_to_world`; world 0's path gives 13.59 m.
    """
    points = np.vstack(
        [[task.start_x, task.start_y], path_to_world(cells), [task.goal_x, task.goal_y]]
    )
    return float(np.sum(np.hypot(*np.diff(points, axis=0).T)))


def world_indices(folder: Path | str) -> list[int]:
    """The world numbers K of the ``world_K.world`` files in ``folder``, ascending.

    Raises
    ------
    InputFileError
        The folder cannot be listed, or holds no world file.
    """
    folder = Path(folder)
    try:
        names = [entry.name for entry in os.scandir(folder)]
    except OSError as exc:
        raise InputFileError(folder, "", f"cannot list folder ({exc.strerror or exc})") from None
    found = sorted(int(m.group(1)) for n in names if (m := _WORLD_FILE.fullmatch(n)))
    if not found:
        raise InputFileError(folder, "", "holds no world_K.world file")
    return found


def world_file(folder: Path | str, index: int) -> Path:
    """``folder/world_K.world``."""
    return Path(folder) / f"world_{index}.world"


def path_file(folder: Path | str, index: int) -> Path:
    """``folder/path_files/path_K.npy``."""
    return Path(folder) / "path_files" / f"path_{index}.npy"


@dataclass(frozen=True, config=STRICT)
class PathClearance:
    """How much room the optimal path has: the report's difficulty measure."""

    mean: float = param(0.0, "m", "Mean distance from the path's points to the nearest surface")
    narrowest: float = param(0.0, "m", "Smallest distance from a path point to a surface")


def path_clearance(world: BarnWorld, cells: npt.ArrayLike) -> PathClearance:
    """Clearance along the optimal path (its cells in world coordinates, run.py's way).

    For every point of the path, the distance to the nearest cylinder's surface; the
    mean of those (lower is harder: the path threads more clutter) and the smallest.
    The path's cells were planned on a grid inflated for the Jackal, so the smallest
    takes few distinct values (multiples of the cell's geometry); the mean separates
    worlds better, and is what the report plots against.
    """
    points = path_to_world(cells)
    if not world.cylinders:
        return PathClearance(mean=math.inf, narrowest=math.inf)
    centres = np.array([(c.x, c.y) for c in world.cylinders])
    radii = np.array([c.radius for c in world.cylinders])
    gaps = np.hypot(*(points[:, None, :] - centres[None, :, :]).transpose(2, 0, 1)) - radii
    nearest = np.min(gaps, axis=1)
    return PathClearance(mean=float(np.mean(nearest)), narrowest=float(np.min(nearest)))


def barn_mapping(
    world: BarnWorld,
    index: int,
    robot: str = "diffbot",
    task: BarnTask = TASK,
) -> dict[str, Any]:
    """World ``index``'s scenario as plain data (what ``iapf barn --export`` writes).

    The start, goal, success radius (``controller.goal_tolerance``) and time limit are
    the task's. The controller may use the robot's whole speed range: its ``v_max``
    and ``omega_max`` are the robot spec's (the package's default controller stops at
    0.5 m/s, which would cap every BARN score). Cylinders may touch
    (``allow_overlap``): BARN lays them on a grid of their own diameter.

    Parameters
    ----------
    world
        The world's cylinders (:func:`load_world`).
    index
        The world number K (names the scenario).
    robot
        A robot name bundled in ``sim_assets/`` or a spec file path.
    task
        The task (the challenge's, by default).

    Raises
    ------
    InputFileError
        Unknown robot, or an invalid spec file.
    """
    spec = load_robot_spec(robot)
    return {
        "name": f"BARN-{index}",
        "problem": "BARN",
        "description": (
            f"BARN world {index} (Daffan/the-barn-challenge, commit bf5a226, MIT licence): "
            f"{len(world.cylinders)} static cylinders"
        ),
        "start": {"x": task.start_x, "y": task.start_y, "theta": task.start_theta},
        "goal": {"x": task.goal_x, "y": task.goal_y},
        "obstacles": [
            {"centre": [round(c.x, 6), round(c.y, 6)], "radius": c.radius} for c in world.cylinders
        ],
        "allow_overlap": True,
        "robot": robot,
        "controller": {
            "goal_tolerance": task.success_radius,
            "v_max": spec.v_max,
            "omega_max": spec.omega_max,
        },
        "simulation": {"time_limit": task.time_limit},
    }


def barn_scenario(
    folder: Path | str, index: int, robot: str = "diffbot", task: BarnTask = TASK
) -> Scenario:
    """The validated scenario of world ``index`` of a BARN folder (:func:`barn_mapping`).

    Raises
    ------
    InputFileError
        The world file is unreadable or invalid, the robot unknown, or the scenario
        does not validate.
    """
    path = world_file(folder, index)
    return scenario_from_mapping(barn_mapping(load_world(path), index, robot, task), path)
