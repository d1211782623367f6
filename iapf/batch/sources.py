"""Where a batch's runs come from: scenario folders, the random generator, sweeps.

:func:`build_specs` is the one place a batch is described; the CLI, the benchmarks
and the tests all call it, so the same arguments give the same runs (and hashes).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

from iapf.batch.errors import BatchError, PlantUnavailableError
from iapf.batch.scenes import SceneConfig, generate_scenes
from iapf.batch.spec import RunSpec
from iapf.batch.sweep import SweepAxis, expand
from iapf.sim.registry import (
    PAIR_PLANTS,
    PAPER_PLANNERS,
    PLANTS,
    RegistryError,
    planner_names,
    plant_names,
)
from iapf.world.caps import MAX_RUNS
from iapf.world.scenario import Scenario, load_scenario

SCENARIO_SUFFIXES = (".yaml", ".yml")


@dataclass(frozen=True)
class BatchPlan:
    """What to run.

    Attributes
    ----------
    scenario_dirs
        Folders of scenario files (``*.yaml``, ``*.yml``), read in name order.
    random
        Number of random scenes (0 for none).
    seed
        Seed of the random scenes.
    scene
        Settings of the random scenes.
    planners, plants
        Names to cross with every scene.
    sweep
        Axes of the parameter grid.
    """

    scenario_dirs: tuple[Path, ...] = ()
    random: int = 0
    seed: int = 0
    scene: SceneConfig = field(default_factory=SceneConfig)
    planners: tuple[str, ...] = PAPER_PLANNERS
    plants: tuple[str, ...] = PAIR_PLANTS
    sweep: tuple[SweepAxis, ...] = ()

    def __post_init__(self) -> None:
        if not self.scenario_dirs and self.random <= 0:
            raise BatchError("nothing to run: give --scenarios DIR and/or --random N")
        if self.random < 0:
            raise BatchError(f"--random must be >= 0, got {self.random}")
        for name in self.planners:
            if name not in planner_names():
                raise BatchError(
                    f"unknown planner {name!r}; choose from {', '.join(planner_names())}"
                )
        for name in self.plants:
            if name not in plant_names():
                raise BatchError(f"unknown plant {name!r}; choose from {', '.join(plant_names())}")
        if not self.planners or not self.plants:
            raise BatchError("give at least one planner and one plant")


def scenarios_from_dir(folder: Path) -> list[Scenario]:
    """Every scenario file in ``folder`` (not recursive), validated, in file-name order.

    Raises
    ------
    BatchError
        The folder is missing or holds no scenario file.
    iapf.core.errors.InputFileError
        A file is invalid (naming the file and the field).
    """
    if not folder.is_dir():
        raise BatchError(f"--scenarios {folder}: not a folder")
    files = sorted(p for p in folder.iterdir() if p.suffix in SCENARIO_SUFFIXES and p.is_file())
    if not files:
        raise BatchError(f"--scenarios {folder}: no *.yaml scenario files")
    return [load_scenario(p) for p in files]


def check_plants(plants: Sequence[str]) -> None:
    """Refuse early a plant this installation cannot build: each plant's factory is
    imported (pybullet, for ``bullet``), none is called, so no client is created.

    Raises
    ------
    PlantUnavailableError
        A plant's factory cannot be loaded here.
    """
    for name in plants:
        try:
            PLANTS.factory(name)
        except RegistryError as exc:
            raise PlantUnavailableError(
                f"the {name} plant is not available here ({exc}); leave it out of --plants"
            ) from None


def check_run_count(scenes: int, plan: BatchPlan) -> None:
    """Refuse a batch of more than :data:`~iapf.world.caps.MAX_RUNS` runs, before any scene
    is generated."""
    runs = scenes * len(plan.planners) * len(plan.plants)
    for axis in plan.sweep:
        runs *= len(axis.values)
    if runs > MAX_RUNS:
        raise BatchError(
            f"{scenes} scenes x {len(plan.planners)} planners x {len(plan.plants)} plants"
            f"{' x the sweep' if plan.sweep else ''} make {runs:,} runs; at most {MAX_RUNS:,} "
            "are allowed in one batch"
        )


def build_specs(plan: BatchPlan) -> list[RunSpec]:
    """Every run of ``plan``: (folder scenes + random scenes) × planners × sweep × plants."""
    scenes: list[tuple[Scenario, int]] = []
    for folder in plan.scenario_dirs:
        scenes += [(s, 0) for s in scenarios_from_dir(Path(folder))]
    check_run_count(len(scenes) + plan.random, plan)
    if plan.random:
        scenes += [(s, plan.seed) for s in generate_scenes(plan.scene, plan.random, plan.seed)]
    return expand(scenes, plan.planners, plan.plants, plan.sweep)
