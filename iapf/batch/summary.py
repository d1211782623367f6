"""Batch summaries: success with a Wilson interval, collisions, path statistics, deviation.

Per planner × plant, over the runs that finished (status ``done``; ``failed`` runs are
counted apart and excluded from every rate):

- success rate with its 95% Wilson score interval;
- collision rate;
- D_trav (Eq. 15) and time to goal, mean and standard deviation over the runs that
  reached the goal (a path length is only comparable between runs that arrived);
- D_min (Eq. 15), mean and standard deviation over all finished runs with obstacles;
- the ideal-vs-physics deviation of physics runs whose kinematic twin (same scene,
  parameters and seed) is in the batch: discrete Fréchet distance
  (:func:`iapf.analysis.deviation.discrete_frechet`) and time-aligned RMS, as mean, median,
  90th percentile and maximum.
"""

from __future__ import annotations

import csv
import math
from collections import deque
from collections.abc import Callable, Iterable, Mapping, Sequence
from concurrent.futures import FIRST_COMPLETED, Executor, Future, wait
from dataclasses import asdict, dataclass, fields, replace
from pathlib import Path
from typing import Any, Final, TypeVar

import numpy as np
from numpy.typing import NDArray

from iapf.analysis.deviation import discrete_frechet, time_aligned_rms
from iapf.batch.store import RunStore
from iapf.core.outfile import open_output
from iapf.sim.record import RunRecord, cell_text

#: Two-sided 95% standard normal quantile.
Z95: Final = 1.959963984540054

IDEAL_PLANT: Final = "kinematic"

_T = TypeVar("_T")


def wilson_interval(successes: int, n: int, z: float = Z95) -> tuple[float, float]:
    """Wilson score interval of a binomial proportion.

    Parameters
    ----------
    successes
        Successes k, ``0 <= k <= n``.
    n
        Trials; with none the interval is (NaN, NaN).
    z
        Normal quantile (1.96 for 95%).

    Returns
    -------
    low, high
        Bounds in [0, 1].
    """
    if n <= 0:
        return math.nan, math.nan
    if not 0 <= successes <= n:
        raise ValueError(f"successes must be in [0, {n}], got {successes}")
    p = successes / n
    z2 = z * z
    denom = 1.0 + z2 / n
    centre = (p + z2 / (2 * n)) / denom
    half = z * math.sqrt(p * (1 - p) / n + z2 / (4 * n * n)) / denom
    # p lies inside the interval mathematically; the clamps only absorb rounding.
    return max(0.0, min(p, centre - half)), min(1.0, max(p, centre + half))


def deviation(
    ideal: dict[str, NDArray[np.float64]], physics: dict[str, NDArray[np.float64]]
) -> tuple[float, float]:
    """(Fréchet distance, time-aligned RMS) [m] between two stored trajectories."""
    a = np.stack([ideal["x"], ideal["y"]], axis=-1)
    b = np.stack([physics["x"], physics["y"]], axis=-1)
    return discrete_frechet(a, b), time_aligned_rms(ideal["t"], a, physics["t"], b)


def _deviation_task(
    run_hash: str, ideal: dict[str, NDArray[np.float64]], physics: dict[str, NDArray[np.float64]]
) -> tuple[str, float, float]:
    frechet, rms = deviation(ideal, physics)
    return run_hash, frechet, rms


def _path(store: RunStore, run_hash: str) -> dict[str, NDArray[np.float64]]:
    traj = store.load_trajectory(run_hash)
    return {k: traj[k] for k in ("t", "x", "y")}


def fill_deviations(
    store: RunStore, hashes: Iterable[str], executor: Executor | None, window: int = 8
) -> int:
    """Compute and store the deviation of every physics run (of ``hashes``) from its twin.

    Runs already holding a value are skipped, so an interrupted export resumes. With
    an ``executor`` the pairs are computed on it, at most ``window`` at a time (only
    the paths travel, not the obstacle tracks); otherwise here. Each value is stored
    as soon as it is known.

    Returns
    -------
    int
        Pairs computed.
    """
    records = store.records(hashes)
    ideal = {r.pair_key: r for r in records if r.plant == IDEAL_PLANT and r.done}
    jobs = deque(
        (r.run_hash, ideal[r.pair_key].run_hash)
        for r in records
        if r.plant != IDEAL_PLANT
        and r.done
        and r.pair_key in ideal
        and math.isnan(r.frechet_to_ideal_m)
    )
    count = len(jobs)
    if executor is None:
        for phys, ide in jobs:
            store.set_deviations([_deviation_task(phys, _path(store, ide), _path(store, phys))])
        return count
    pending: set[Future[tuple[str, float, float]]] = set()
    while jobs or pending:
        while jobs and len(pending) < window:
            phys, ide = jobs.popleft()
            pending.add(
                executor.submit(_deviation_task, phys, _path(store, ide), _path(store, phys))
            )
        finished, pending = wait(pending, return_when=FIRST_COMPLETED)
        store.set_deviations([f.result() for f in finished])
    return count


@dataclass(frozen=True)
class GroupSummary:
    """Summary of one planner × plant group (see the module docstring; lengths in m, times in s).

    ``success_ci95_low``/``_high`` bound the success rate; ``*_std`` are sample
    standard deviations (ddof = 1; NaN under two values); ``frechet_*`` and ``rms_*``
    are NaN when no run of the group has an ideal twin.
    """

    planner: str
    plant: str
    runs: int
    failed: int
    successes: int
    success_rate: float
    success_ci95_low: float
    success_ci95_high: float
    collision_rate: float
    d_trav_mean_m: float
    d_trav_std_m: float
    d_min_mean_m: float
    d_min_std_m: float
    time_to_goal_mean_s: float
    time_to_goal_std_s: float
    deviation_pairs: int
    frechet_mean_m: float
    frechet_median_m: float
    frechet_p90_m: float
    frechet_max_m: float
    rms_mean_m: float
    rms_median_m: float
    agreeing: int = 0
    ties: int = 0
    disagreeing: int = 0
    sensing: str = "truth"


def _stats(values: Sequence[float]) -> tuple[float, float]:
    finite = [v for v in values if math.isfinite(v)]
    if not finite:
        return math.nan, math.nan
    std = float(np.std(finite, ddof=1)) if len(finite) > 1 else math.nan
    return float(np.mean(finite)), std


def _quantiles(values: Sequence[float]) -> tuple[float, float, float, float]:
    finite = np.array([v for v in values if math.isfinite(v)])
    if finite.size == 0:
        return math.nan, math.nan, math.nan, math.nan
    mean = float(finite.mean())
    median, p90 = (float(q) for q in np.quantile(finite, [0.5, 0.9]))
    return mean, median, p90, float(finite.max())


def summarize_group(records: Sequence[RunRecord], planner: str, plant: str) -> GroupSummary:
    """The :class:`GroupSummary` of ``records`` (already of one planner and plant)."""
    done = [r for r in records if r.done]
    n = len(done)
    wins = sum(r.reached for r in done)
    low, high = wilson_interval(wins, n)
    reached = [r for r in done if r.reached]
    d_trav = _stats([r.number("d_trav_m") for r in reached])
    d_min = _stats([r.number("d_min_m") for r in done])
    ttg = _stats([r.number("time_to_goal_s") for r in reached])
    fr = [r.frechet_to_ideal_m for r in done if math.isfinite(r.frechet_to_ideal_m)]
    rms = _quantiles([r.rms_to_ideal_m for r in done])
    f_mean, f_med, f_p90, f_max = _quantiles(fr)
    return GroupSummary(
        planner=planner,
        plant=plant,
        runs=n,
        failed=len(records) - n,
        successes=wins,
        success_rate=wins / n if n else math.nan,
        success_ci95_low=low,
        success_ci95_high=high,
        collision_rate=sum(r.collided for r in done) / n if n else math.nan,
        d_trav_mean_m=d_trav[0],
        d_trav_std_m=d_trav[1],
        d_min_mean_m=d_min[0],
        d_min_std_m=d_min[1],
        time_to_goal_mean_s=ttg[0],
        time_to_goal_std_s=ttg[1],
        deviation_pairs=len(fr),
        frechet_mean_m=f_mean,
        frechet_median_m=f_med,
        frechet_p90_m=f_p90,
        frechet_max_m=f_max,
        rms_mean_m=rms[0],
        rms_median_m=rms[1],
    )


def group_by(items: Iterable[_T], key: Callable[[_T], Any]) -> dict[Any, list[_T]]:
    """``items`` bucketed by ``key(item)``, buckets in sorted key order."""
    out: dict[Any, list[_T]] = {}
    for item in items:
        out.setdefault(key(item), []).append(item)
    return dict(sorted(out.items(), key=lambda kv: str(kv[0])))


def summarize(
    records: Sequence[RunRecord], verdicts: Mapping[str, str] | None = None
) -> list[GroupSummary]:
    """One :class:`GroupSummary` per planner × plant × sensing present in ``records`` (a
    planner's truth and lidar runs side by side); ``verdicts`` (the ``agreement``
    label by run hash) fills in the verdict counts."""
    groups = group_by(records, lambda r: (r.planner, r.plant, r.sensing))
    out = []
    for (planner, plant, sensing), group in groups.items():
        summary = replace(summarize_group(group, planner, plant), sensing=sensing)
        if verdicts:
            labels = [verdicts[r.run_hash] for r in group if r.run_hash in verdicts]
            summary = replace(
                summary,
                agreeing=labels.count("agrees"),
                ties=labels.count("tie"),
                disagreeing=sum(label not in ("agrees", "tie") for label in labels),
            )
        out.append(summary)
    return out


def write_summary_csv(path: Path, summaries: Sequence[GroupSummary]) -> None:
    """``summary.csv``: one row per planner × plant (:class:`GroupSummary` columns)."""
    names = [f.name for f in fields(GroupSummary)]
    with open_output(path, newline="") as fh:
        writer = csv.writer(fh, lineterminator="\n")
        writer.writerow(names)
        for s in summaries:
            values = asdict(s)
            writer.writerow([cell_text(values[n]) for n in names])
