"""The table of limits: every count and size a file, a flag or a manifest can set.

Each limit is declared here once, with its unit and why it is where it is, and used
where its field is declared (a pydantic ``le=``/``max_length=``, or a check), so a
value past it is refused in one line naming the field and the limit before any work
starts. ``docs/limits.md`` is :func:`caps_markdown` of :data:`CAPS` (a test keeps them
equal). The limits of one run's length (``simulation.time_limit``, control steps,
physics substeps) and of a YAML file (bytes, depth, nodes) live beside their checks,
in :mod:`iapf.world.settings` and :mod:`iapf.world.yamlio`, and are listed here too.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Final

from iapf.core.planners import MAX_GOAL_EXPONENT
from iapf.world.robot import MAX_BODY_HEIGHT, MAX_DRIVER_PERIOD
from iapf.world.settings import MAX_CONTROL_STEPS, MAX_PHYSICS_SUBSTEPS, MAX_TIME_LIMIT
from iapf.world.yamlio import MAX_YAML_BYTES, MAX_YAML_DEPTH, MAX_YAML_NODES

#: Most obstacles in one scene (a file, random scenes, a study). BARN's densest worlds
#: hold a few hundred cylinders; the field of 1,000 obstacles on ``iapf field``'s
#: largest grid costs about a minute, 6,000 took over three.
MAX_OBSTACLES: Final = 1_000
#: Longest scenario name [characters]: names go into every table, figure title and
#: file name (as a slug); Python's CSV reader refuses fields over 131,072.
MAX_NAME_CHARS: Final = 200
#: Most random scenes of one batch (``--random``, ``random`` in a manifest).
MAX_RANDOM_SCENES: Final = 100_000
#: Most runs of one batch job (scenes x planners x plants x sweep points): a store of
#: 10^6 rows and their trajectories is about 100 GB.
MAX_RUNS: Final = 1_000_000
#: Largest seed: a signed 64-bit integer, as the run store keeps it.
MAX_SEED: Final = 2**63 - 1
#: Most draws of one random scene before the generator gives up.
MAX_ATTEMPTS: Final = 100_000
#: Most scenes per obstacle count of a study.
MAX_SCENES_PER_COUNT: Final = 10_000
#: Largest side of a random arena [m].
MAX_ARENA_M: Final = 1_000.0
#: Most cells of a path-check occupancy grid (width x height / resolution^2): 10^7
#: booleans are 10 MB and a search of a few seconds.
MAX_GRID_CELLS: Final = 10_000_000
#: Most values on one sweep axis, and most sweep axes.
MAX_SWEEP_VALUES: Final = 1_000


@dataclass(frozen=True)
class Cap:
    """One row of the table: what is limited, where it is set, the limit, its unit."""

    what: str
    where: str
    limit: int | float
    unit: str


CAPS: Final = (
    Cap("obstacles in a scene", "obstacles, --obstacles, scene.max_obstacles", MAX_OBSTACLES, "1"),
    Cap("scenario name", "name", MAX_NAME_CHARS, "characters"),
    Cap("random scenes of a batch", "--random, random", MAX_RANDOM_SCENES, "1"),
    Cap("runs of a batch", "scenes x planners x plants x sweep points", MAX_RUNS, "1"),
    Cap("seed", "--seed, seed", MAX_SEED, "1"),
    Cap("draws per random scene", "scene.max_attempts", MAX_ATTEMPTS, "1"),
    Cap(
        "scenes per obstacle count",
        "--scenes-per-count, scenes_per_count",
        MAX_SCENES_PER_COUNT,
        "1",
    ),
    Cap("arena side", "scene.width, scene.height", MAX_ARENA_M, "m"),
    Cap(
        "occupancy-grid cells",
        "(width / grid_resolution) x (height / grid_resolution)",
        MAX_GRID_CELLS,
        "1",
    ),
    Cap("values of a sweep axis, and axes", "--sweep, sweep", MAX_SWEEP_VALUES, "1"),
    Cap("goal exponent", "planners.iapf.n", MAX_GOAL_EXPONENT, "1"),
    Cap("simulated time of a run", "simulation.time_limit", MAX_TIME_LIMIT, "s"),
    Cap("control steps of a run", "simulation.time_limit / simulation.dt", MAX_CONTROL_STEPS, "1"),
    Cap(
        "physics substeps of a run",
        "simulation.time_limit / physics.physics_dt",
        MAX_PHYSICS_SUBSTEPS,
        "1",
    ),
    Cap("chassis height", "robot.body_height", MAX_BODY_HEIGHT, "m"),
    Cap("driver loop period", "robot.driver_period", MAX_DRIVER_PERIOD, "s"),
    Cap("YAML file size", "any YAML file", MAX_YAML_BYTES, "bytes"),
    Cap("YAML nesting depth", "any YAML file", MAX_YAML_DEPTH, "levels"),
    Cap("YAML nodes", "any YAML file", MAX_YAML_NODES, "1"),
)


def caps_markdown() -> str:
    """The Markdown table of :data:`CAPS`, as ``docs/limits.md`` holds it."""
    lines = ["| what | set by | limit | unit |", "| --- | --- | --- | --- |"]
    lines += [f"| {c.what} | {c.where} | {c.limit:,} | {c.unit} |" for c in CAPS]
    return "\n".join(lines) + "\n"
