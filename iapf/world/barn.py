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
- :func:`world_indices` lists the worlds a folder holds (:func:`worlds_folder` finds
  that folder: the one given or its ``BARN/``), :func:`path_clearance` is the
  difficulty measure the report plots against.

Reading the files (safely) is :mod:`iapf.world.barn_files`' business; its names are
available from here too.
"""

from __future__ import annotations

import math
import os
import re
from pathlib import Path
from typing import Any, Final

import numpy as np
import numpy.typing as npt
from pydantic.dataclasses import dataclass

from iapf.core.errors import InputFileError
from iapf.core.params import STRICT, param
from iapf.world.barn_files import (
    CELL,
    MAX_PATH_BYTES,
    MAX_WORLD_BYTES,
    BarnWorld,
    Cylinder,
    load_path_cells,
    load_world,
    parse_xml,
)
from iapf.world.robot import load_robot_spec
from iapf.world.scenario import Scenario, scenario_from_mapping

__all__ = [
    "CELL",
    "MAX_PATH_BYTES",
    "MAX_WORLD_BYTES",
    "TASK",
    "BarnTask",
    "BarnWorld",
    "Cylinder",
    "PathClearance",
    "barn_mapping",
    "barn_scenario",
    "load_path_cells",
    "load_world",
    "optimal_path_length",
    "parse_xml",
    "path_clearance",
    "path_file",
    "path_to_world",
    "world_file",
    "world_indices",
    "worlds_folder",
]

_WORLD_FILE: Final = re.compile(r"world_(\d+)\.world")


@dataclass(frozen=True, config=STRICT)
class BarnTask:
    """The navigation task of every BARN world, as the challenge's ``run.py`` sets it.

    Source: ``Daffan/the-barn-challenge`` (commit bf5a226), ``run.py``: ``INIT_POSITION
    = [-2.25, 3, 1.57]``, ``GOAL_POSITION = [0, 10]`` (relative to the start), success
    when the distance to the goal is at most 1 m, the run cut at 100 s; the optimal
    time is the path length over the Jackal's 2 m/s.

    The two rates are not in ``run.py``: the planner runs at the challenge's baseline
    rate (its move_base DWA, ``jackal_helper/configs/params/base_local_planner_params.yaml``
    at commit 638a7a3: ``controller_frequency: 20.0``), and the physics step is this
    package's choice for BARN (docs/barn.md, "Rates": the largest step that keeps the
    robot's 1 kHz motor driver and changes no outcome of the 150 shipped worlds against
    the default 0.5 ms).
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
    control_period: float = param(
        0.05,
        "s",
        "Planner and controller period (the baseline move_base's controller_frequency 20 Hz)",
        gt=0,
    )
    physics_dt: float = param(
        0.001, "s", "Physics step of the physics plants (one step per 1 kHz driver tick)", gt=0
    )


#: The one task every world shares.
TASK: Final = BarnTask()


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


def worlds_folder(folder: Path | str) -> Path:
    """The folder that holds the worlds: ``folder`` itself, or, when it holds no world
    file, its ``BARN/`` folder (the challenge keeps its worlds in ``worlds/BARN/``, and
    a copy with its licence and README beside that folder is laid out the same way).

    Raises
    ------
    InputFileError
        Neither holds a world file (naming ``folder``), or ``folder`` cannot be listed.
    """
    folder = Path(folder)
    try:
        world_indices(folder)
    except InputFileError:
        inner = folder / "BARN"
        if inner.is_dir() and not inner.is_symlink():
            try:
                world_indices(inner)
            except InputFileError:
                pass
            else:
                return inner
        raise
    return folder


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
    0.5 m/s, which would cap every BARN score). The control period and physics step
    are the task's (:class:`BarnTask`). Cylinders may touch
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
    if robot.endswith((".yaml", ".yml")):  # a spec file: relative to here, not the world's
        robot = str(Path(robot).resolve())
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
        "simulation": {"time_limit": task.time_limit, "dt": task.control_period},
        "physics": {"physics_dt": task.physics_dt},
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
