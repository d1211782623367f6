"""The tables and the figure of a BARN batch (:mod:`iapf.batch.barn`'s runs and summary).

- ``barn_runs.csv``: one row a run (:class:`~iapf.batch.barn.BarnRun`);
- ``barn_summary.csv``: one row a planner × plant (:class:`~iapf.batch.barn.BarnSummary`);
- ``barn_worlds.csv``: one row a world, its figures and each planner × plant's outcome
  and score;
- ``barn.md``: the summary beside the challenge's published DWA row, labelled with how
  that row was measured;
- ``figures/barn_score_vs_clearance.png``: each world's outcome and score against its
  mean clearance along the optimal path.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Sequence
from dataclasses import asdict, fields
from pathlib import Path
from typing import Any, Final

from iapf.batch.barn import BarnRun, BarnSummary, BarnWorldInfo, group_runs
from iapf.core.outfile import open_output, output_dir, write_output
from iapf.report.figures_style import save_figure
from iapf.sim.record import cell_text

#: The published baseline row, and how it was measured (the challenge's README).
PUBLISHED_DWA: Final = {
    "planner": "dwa (published)",
    "measured": (
        "move_base DWA, Gazebo, laser sensing, Jackal; 50 uniformly sampled worlds x 10 runs"
    ),
    "success_rate": 0.88,
    "collision_rate": 0.048,
    "timeout_rate": 0.072,
    "mean_time_s": 33.5,
    "mean_score": 0.1693,
}
#: Most worlds one selection may name (BARN has 300; the cap bounds a typo's cost).


def _write_csv(path: Path, names: Sequence[str], rows: Sequence[dict[str, Any]]) -> Path:
    with open_output(path, newline="") as fh:
        writer = csv.writer(fh, lineterminator="\n")
        writer.writerow(names)
        for row in rows:
            writer.writerow([cell_text(row[n]) for n in names])
    return path


def world_table(
    runs: Sequence[BarnRun], worlds: Sequence[BarnWorldInfo]
) -> tuple[list[str], list[dict[str, Any]]]:
    """The per-world table: the world's figures, then each planner × plant's outcome
    and score."""
    groups = sorted({(b.planner, b.plant) for b in runs})
    names = ["world", "cylinders", "optimal_length_m", "clearance_mean_m", "clearance_min_m"]
    for planner, plant in groups:
        names += [f"{planner}/{plant} outcome", f"{planner}/{plant} score"]
    by_key = {(b.world, b.planner, b.plant): b for b in runs}
    rows = []
    for w in worlds:
        row: dict[str, Any] = {
            "world": w.index,
            "cylinders": len(w.scenario.obstacles),
            "optimal_length_m": w.optimal_length_m,
            "clearance_mean_m": w.clearance.mean,
            "clearance_min_m": w.clearance.narrowest,
        }
        for planner, plant in groups:
            found = by_key.get((w.index, planner, plant))
            row[f"{planner}/{plant} outcome"] = found.outcome if found else ""
            row[f"{planner}/{plant} score"] = found.score if found else math.nan
        rows.append(row)
    return names, rows


def _cell(value: float, digits: int = 3) -> str:
    return "-" if math.isnan(value) else f"{value:.{digits}f}"


def barn_markdown(summaries: Sequence[BarnSummary], worlds: int, sensing: str = "truth") -> str:
    """``barn.md``: the summary beside the published DWA row, labelled (``sensing``: what
    the planners saw, ``truth`` or ``lidar``)."""
    d = PUBLISHED_DWA
    seen = (
        "Obstacles as the robot's laser shows them (`sensing: lidar`, docs/sensing.md)"
        if sensing == "lidar"
        else "Obstacles known to the planner (the scenario's cylinders), no sensing"
    )
    given = (
        "here the planners see through a simulated laser, not Gazebo's"
        if sensing == "lidar"
        else "here every planner is given the map"
    )
    lines = [
        f"# BARN: {worlds} worlds",
        "",
        f"{seen}; the "
        "challenge's task and score (`docs/barn.md`). Rates over finished runs, with 95% "
        "Wilson intervals; mean time over successful runs; mean score over all runs.",
        "",
        "| planner | plant | runs | success [95% CI] | collision [95% CI] | timeout [95% CI] "
        "| mean time [s] | mean score | physics runs agreeing with their ideal twin |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for s in summaries:
        agreeing = round(s.agree_rate * s.judged_pairs) if s.judged_pairs else 0
        agree = "-" if s.judged_pairs == 0 else f"{agreeing} of {s.judged_pairs}"
        lines.append(
            f"| {s.planner} | {s.plant} | {s.runs} "
            f"| {_cell(s.success_rate, 2)} [{_cell(s.success_ci95_low, 2)}, "
            f"{_cell(s.success_ci95_high, 2)}] "
            f"| {_cell(s.collision_rate, 3)} [{_cell(s.collision_ci95_low, 2)}, "
            f"{_cell(s.collision_ci95_high, 2)}] "
            f"| {_cell(s.timeout_rate, 3)} [{_cell(s.timeout_ci95_low, 2)}, "
            f"{_cell(s.timeout_ci95_high, 2)}] "
            f"| {_cell(s.mean_time_s, 1)} | {_cell(s.mean_score, 4)} | {agree} |"
        )
    lines += [
        f"| {d['planner']} | Gazebo (not this package) | 500 | {d['success_rate']:.2f} "
        f"| {d['collision_rate']:.3f} | {d['timeout_rate']:.3f} | {d['mean_time_s']:.1f} "
        f"| {d['mean_score']:.4f} | - |",
        "",
        f"The published row was measured otherwise: {d['measured']}. It is not a "
        f"like-for-like comparison: {given}.",
        "",
    ]
    return "\n".join(lines)


def write_barn_tables(
    out: Path,
    runs: Sequence[BarnRun],
    summaries: Sequence[BarnSummary],
    worlds: Sequence[BarnWorldInfo],
    sensing: str = "truth",
) -> list[Path]:
    """``barn_runs.csv``, ``barn_summary.csv``, ``barn_worlds.csv`` and ``barn.md``."""
    written = [
        _write_csv(
            out / "barn_runs.csv", [f.name for f in fields(BarnRun)], [asdict(b) for b in runs]
        ),
        _write_csv(
            out / "barn_summary.csv",
            [f.name for f in fields(BarnSummary)],
            [asdict(s) for s in summaries],
        ),
    ]
    names, rows = world_table(runs, worlds)
    written.append(_write_csv(out / "barn_worlds.csv", names, rows))
    md = out / "barn.md"
    write_output(md, barn_markdown(summaries, len(worlds), sensing))
    written.append(md)
    return written


_OUTCOME_STYLE: Final = {
    "success": ("tab:green", "o"),
    "collision": ("tab:red", "x"),
    "timeout": ("tab:orange", "s"),
    "fault": ("tab:purple", "^"),
}


def write_barn_figure(out: Path, runs: Sequence[BarnRun]) -> Path:
    """``figures/barn_score_vs_clearance.png``: each world's score and outcome against its
    mean clearance along the optimal path, one panel per planner × plant."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    groups = group_runs(runs)
    cols = min(3, len(groups))
    nrows = math.ceil(len(groups) / cols)
    fig, axes = plt.subplots(
        nrows, cols, figsize=(4.2 * cols, 3.2 * nrows), squeeze=False, sharex=True, sharey=True
    )
    for ax, ((planner, plant), group) in zip(axes.flat, groups.items(), strict=False):
        for outcome, (colour, marker) in _OUTCOME_STYLE.items():
            picked = [b for b in group if b.outcome == outcome]
            if picked:
                ax.scatter(
                    [b.clearance_mean_m for b in picked],
                    [b.score for b in picked],
                    c=colour,
                    marker=marker,
                    s=18,
                    label=f"{outcome} ({len(picked)})",
                )
        ax.set_title(f"{planner} / {plant}", fontsize=9)
        ax.legend(fontsize=7, loc="best", framealpha=0.6)
        ax.grid(alpha=0.3)
    for ax in axes.flat[len(groups) :]:
        ax.set_visible(False)
    for ax in axes[-1]:
        ax.set_xlabel("mean path clearance [m]")
    for ax in axes[:, 0]:
        ax.set_ylabel("score (0.5 best)")
    fig.suptitle(
        "Score and outcome of each world against the mean clearance along its optimal path "
        "(lower: harder)",
        fontsize=9,
    )
    fig.tight_layout()
    path = output_dir(out, "figures") / "barn_score_vs_clearance.png"
    save_figure(fig, path, dpi=100)
    plt.close(fig)
    return path
