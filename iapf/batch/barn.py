"""BARN on the batch engine: which worlds, their runs, and the challenge's tables.

- :func:`parse_worlds` reads ``--worlds`` (``0-299``, ``0,2,10-20``) and
  :func:`select_worlds` picks the worlds a folder holds among them, or a uniform
  sample of ``--sample N`` of them, seeded (``numpy.random.default_rng(seed)``
  choosing N without replacement, as the challenge samples its 50 test worlds);
- :func:`load_barn_worlds` reads each world (:mod:`iapf.world.barn`) with its optimal
  path length and its difficulty (the mean clearance along the optimal path);
- :func:`barn_specs` is the batch's runs: world × planner × plant;
- :func:`judge_records` turns the store's records into :class:`BarnRun` rows: the challenge's
  outcome, time and score (:mod:`iapf.analysis.barn_score`) and, for each physics
  run, the package's agreement verdict against its ideal twin (the one every job
  writes: :class:`iapf.batch.verdicts.TwinJudge`, through
  :func:`iapf.batch.export.export_batch`);
- :func:`summarize_barn` gives success, collision and timeout rates with 95% Wilson
  intervals, mean time and mean score per planner × plant;
- :mod:`iapf.batch.barn_tables` writes them.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Final

import numpy as np
import yaml

from iapf.analysis.agreement import Agreement
from iapf.analysis.barn_score import OUTCOMES, judge_barn_run
from iapf.batch.errors import BatchError
from iapf.batch.spec import RunSpec
from iapf.batch.summary import wilson_interval
from iapf.core.outfile import write_output
from iapf.sim.record import RunRecord
from iapf.world.barn import (
    PathClearance,
    barn_mapping,
    load_path_cells,
    load_world,
    optimal_path_length,
    path_clearance,
    path_file,
    world_file,
    world_indices,
)
from iapf.world.scenario import Scenario, scenario_from_mapping

#: Largest world number a selection may name (BARN has 300; the cap bounds a typo's cost).
MAX_WORLD_INDEX: Final = 100_000
_RANGE: Final = re.compile(r"(\d+)(?:-(\d+))?")


@dataclass(frozen=True)
class BarnWorldInfo:
    """One world of a run: its scenario, optimal path length and difficulty."""

    index: int
    scenario: Scenario
    optimal_length_m: float
    clearance: PathClearance


@dataclass(frozen=True)
class BarnRun:
    """One run as the challenge judges it, with the package's reason and verdict.

    ``agrees`` and ``agreement`` are the verdict against the ideal twin of a physics
    run (``agrees`` is None for an ideal run, or a physics run without its twin).
    """

    world: int
    planner: str
    plant: str
    outcome: str
    reason: str
    success: bool
    time_s: float
    score: float
    optimal_length_m: float
    clearance_mean_m: float
    frechet_to_ideal_m: float
    agrees: bool | None
    agreement: str
    run_hash: str


@dataclass(frozen=True)
class BarnSummary:
    """One planner × plant over the worlds run (rates over finished runs).

    ``mean_time_s`` is over the successful runs; ``mean_score`` over all (a failure
    scores 0); ``agree_rate`` over the physics runs judged against an ideal twin.
    """

    planner: str
    plant: str
    runs: int
    failed: int
    success_rate: float
    success_ci95_low: float
    success_ci95_high: float
    collision_rate: float
    collision_ci95_low: float
    collision_ci95_high: float
    timeout_rate: float
    timeout_ci95_low: float
    timeout_ci95_high: float
    fault_rate: float
    mean_time_s: float
    mean_score: float
    judged_pairs: int
    agree_rate: float


def parse_worlds(text: str) -> tuple[int, ...]:
    """``"0-299"`` or ``"0,2,10-20"`` -> the world numbers, ascending, without repeats.

    Raises
    ------
    BatchError
        An item that is not ``N`` or ``A-B`` with ``A <= B``, or a number past
        :data:`MAX_WORLD_INDEX`.
    """
    found: set[int] = set()
    for item in text.split(","):
        match = _RANGE.fullmatch(item.strip())
        if match is None:
            raise BatchError(f"--worlds {text!r}: {item.strip()!r} is not N or A-B")
        low = int(match.group(1))
        high = int(match.group(2)) if match.group(2) is not None else low
        if low > high or high > MAX_WORLD_INDEX:
            raise BatchError(
                f"--worlds {text!r}: {item.strip()!r} is not a range A-B with A <= B "
                f"<= {MAX_WORLD_INDEX}"
            )
        found.update(range(low, high + 1))
    return tuple(sorted(found))


def select_worlds(
    available: Sequence[int], worlds: str = "", sample: int = 0, seed: int = 0
) -> list[int]:
    """The worlds to run: those of ``available`` named by ``worlds`` (all when empty),
    then, if ``sample`` > 0, ``sample`` of them drawn uniformly without replacement
    with ``numpy.random.default_rng(seed)``, ascending.

    Raises
    ------
    BatchError
        No available world is named, or a sample larger than the worlds to draw from.
    """
    named = set(parse_worlds(worlds)) if worlds else None
    pool = [k for k in sorted(available) if named is None or k in named]
    if not pool:
        raise BatchError(f"--worlds {worlds}: none of these worlds is in the folder")
    if sample < 0:
        raise BatchError(f"--sample must be >= 0, got {sample}")
    if sample == 0:
        return pool
    if sample > len(pool):
        raise BatchError(f"--sample {sample}: only {len(pool)} worlds to draw from")
    chosen = np.random.default_rng(seed).choice(pool, size=sample, replace=False)
    return sorted(int(k) for k in chosen)


def load_barn_worlds(folder: Path, indices: Sequence[int], robot: str) -> list[BarnWorldInfo]:
    """Each world of ``indices``: its validated scenario for ``robot``, L and clearance.

    Raises
    ------
    iapf.core.errors.InputFileError
        A world or path file is missing, unreadable or invalid (naming the file).
    """
    out = []
    for k in indices:
        world = load_world(world_file(folder, k))
        cells = load_path_cells(path_file(folder, k))
        scenario = scenario_from_mapping(barn_mapping(world, k, robot), world_file(folder, k))
        out.append(
            BarnWorldInfo(k, scenario, optimal_path_length(cells), path_clearance(world, cells))
        )
    return out


def available_worlds(folder: Path) -> list[int]:
    """The world numbers of ``folder`` (:func:`iapf.world.barn.world_indices`)."""
    return world_indices(folder)


def export_scenarios(worlds: Sequence[BarnWorldInfo], out: Path, robot: str) -> list[Path]:
    """Write each world's scenario as ``out/barn_K.yaml``, a file ``iapf run`` accepts.

    The files hold the validated scenario in full (every parameter at its value),
    with the robot as ``robot`` named it: a bundled name, or a spec file's absolute path.
    """
    out.mkdir(parents=True, exist_ok=True)
    written: list[Path] = []
    for info in worlds:
        data = info.scenario.model_dump(mode="json")
        data["robot"] = str(Path(robot).resolve()) if robot.endswith((".yaml", ".yml")) else robot
        path = out / f"barn_{info.index}.yaml"
        header = f"# {info.scenario.description}\n"
        written.append(write_output(path, header + yaml.safe_dump(data, sort_keys=False)))
    return written


def barn_specs(
    worlds: Sequence[BarnWorldInfo], planners: Sequence[str], plants: Sequence[str]
) -> list[RunSpec]:
    """Every run: world × planner × plant (the physics runs' ideal twins share a key)."""
    return [
        RunSpec(w.scenario, planner, plant)
        for w in worlds
        for planner in planners
        for plant in plants
    ]


def judge_records(
    records: Sequence[RunRecord],
    worlds: Sequence[BarnWorldInfo],
    verdicts: Mapping[str, Agreement],
) -> list[BarnRun]:
    """The store's finished records of a BARN batch, judged by the challenge's rules, each
    physics run with its verdict against the ideal twin (``verdicts`` by run hash, as
    :func:`iapf.batch.export.export_batch` judged them)."""
    by_name = {w.scenario.name: w for w in worlds}
    done = [r for r in records if r.done and r.scenario in by_name]
    out = []
    for r in done:
        info = by_name[r.scenario]
        judged = judge_barn_run(
            r.reason,
            final_distance_m=r.number("e_rg_m"),
            collided=r.collided,
            time_to_goal_s=r.number("time_to_goal_s"),
            end_time_s=r.number("sim_time_s"),
            optimal_length_m=info.optimal_length_m,
        )
        verdict = verdicts.get(r.run_hash)
        agrees = None if verdict is None else verdict.agrees
        why = "" if verdict is None else verdict.reason
        out.append(
            BarnRun(
                world=info.index,
                planner=r.planner,
                plant=r.plant,
                outcome=judged.outcome,
                reason=judged.reason,
                success=judged.success,
                time_s=judged.time_s,
                score=judged.score,
                optimal_length_m=info.optimal_length_m,
                clearance_mean_m=info.clearance.mean,
                frechet_to_ideal_m=r.frechet_to_ideal_m,
                agrees=agrees,
                agreement=why,
                run_hash=r.run_hash,
            )
        )
    out.sort(key=lambda b: (b.world, b.planner, b.plant))
    return out


def group_runs(runs: Sequence[BarnRun]) -> dict[tuple[str, str], list[BarnRun]]:
    """Runs by (planner, plant), in sorted order."""
    out: dict[tuple[str, str], list[BarnRun]] = {}
    for b in runs:
        out.setdefault((b.planner, b.plant), []).append(b)
    return dict(sorted(out.items()))


def _rate(k: int, n: int) -> tuple[float, float, float]:
    low, high = wilson_interval(k, n)
    return (k / n if n else math.nan), low, high


def summarize_barn(runs: Sequence[BarnRun], failed: int = 0) -> list[BarnSummary]:
    """One :class:`BarnSummary` per planner × plant of ``runs``.

    ``failed`` is the number of runs of the batch that raised or whose worker died
    (they are not in ``runs``, and are reported apart, not counted in any rate).
    """
    out = []
    for (planner, plant), group in group_runs(runs).items():
        n = len(group)
        counts = {o: sum(b.outcome == o for b in group) for o in OUTCOMES}
        success = _rate(counts["success"], n)
        collision = _rate(counts["collision"], n)
        timeout = _rate(counts["timeout"], n)
        times = [b.time_s for b in group if b.success]
        judged = [b.agrees for b in group if b.agrees is not None]
        out.append(
            BarnSummary(
                planner=planner,
                plant=plant,
                runs=n,
                failed=failed,
                success_rate=success[0],
                success_ci95_low=success[1],
                success_ci95_high=success[2],
                collision_rate=collision[0],
                collision_ci95_low=collision[1],
                collision_ci95_high=collision[2],
                timeout_rate=timeout[0],
                timeout_ci95_low=timeout[1],
                timeout_ci95_high=timeout[2],
                fault_rate=counts["fault"] / n,
                mean_time_s=float(np.mean(times)) if times else math.nan,
                mean_score=float(np.mean([b.score for b in group])),
                judged_pairs=len(judged),
                agree_rate=sum(judged) / len(judged) if judged else math.nan,
            )
        )
    return out


def worst_worlds(runs: Sequence[BarnRun], planner: str, count: int) -> list[int]:
    """The ``count`` worlds where ``planner`` scored least, summed over its plants
    (ties: the more cluttered world first, then the lower number)."""
    totals: dict[int, tuple[float, float]] = {}
    for b in runs:
        if b.planner == planner:
            score, clearance = totals.get(b.world, (0.0, b.clearance_mean_m))
            totals[b.world] = (score + b.score, clearance)
    ranked = sorted(totals, key=lambda k: (totals[k][0], totals[k][1], k))
    return ranked[:count]
