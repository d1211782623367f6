"""Batch figures: success against obstacle count, sweep heatmaps, deviation CDF.

Written with matplotlib's Agg backend (no display needed); every function returns
the paths it wrote.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from iapf.batch.summary import group_by, wilson_interval
from iapf.report.figures_style import save_figure
from iapf.sim.record import RunRecord, swept_names


def _figure(width: float, height: float) -> Any:
    """A Figure of ``width`` x ``height`` inches with its own Agg canvas (no pyplot)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width, height))
    FigureCanvasAgg(fig)
    return fig


def _done(records: Sequence[RunRecord]) -> list[RunRecord]:
    return [r for r in records if r.done]


def _swept(record: RunRecord) -> dict[str, float]:
    return dict(record.overrides)


def success_vs_obstacles(records: Sequence[RunRecord], path: Path) -> Path | None:
    """Success rate (95% Wilson bars) against obstacle count, one line per planner × plant."""
    done = _done(records)
    if not done:
        return None
    fig = _figure(6.4, 4.0)
    ax = fig.subplots()
    for (planner, plant), group in group_by(done, lambda r: (r.planner, r.plant)).items():
        by_count = group_by(group, lambda r: r.n_obstacles)
        counts = sorted(by_count, key=int)
        rate, low, high = [], [], []
        for c in counts:
            g = by_count[c]
            k = sum(r.reached for r in g)
            lo, hi = wilson_interval(k, len(g))
            rate.append(k / len(g))
            low.append(k / len(g) - lo)
            high.append(hi - k / len(g))
        ax.errorbar(
            counts, rate, yerr=[low, high], marker="o", capsize=3, label=f"{planner} / {plant}"
        )
    ax.set_xlabel("obstacles in the scene")
    ax.set_ylabel("success rate (95% Wilson interval)")
    ax.set_ylim(-0.02, 1.02)
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    save_figure(fig, path, 120)
    return path


def _grid(group: Sequence[RunRecord], a: str, b: str) -> tuple[list[float], list[float], Any, Any]:
    xs = sorted({_swept(r)[a] for r in group})
    ys = sorted({_swept(r)[b] for r in group})
    success = np.full((len(ys), len(xs)), np.nan)
    d_min = np.full((len(ys), len(xs)), np.nan)
    for (x, y), cell in group_by(group, lambda r: (_swept(r)[a], _swept(r)[b])).items():
        i, j = ys.index(y), xs.index(x)
        success[i, j] = np.mean([r.reached for r in cell])
        finite = [r.number("d_min_m") for r in cell if math.isfinite(r.number("d_min_m"))]
        d_min[i, j] = np.mean(finite) if finite else np.nan
    return xs, ys, success, d_min


def sweep_heatmaps(records: Sequence[RunRecord], folder: Path) -> list[Path]:
    """For each pair of parameters swept over 2+ values: success and mean D_min [m] maps.

    One figure per pair, ``heatmap_<a>_<b>.png``, with a column per planner × plant
    (only groups where both parameters apply) and the two quantities in rows.
    """
    done = _done(records)
    names = [
        n for n in swept_names(done) if len({_swept(r)[n] for r in done if n in _swept(r)}) > 1
    ]
    written: list[Path] = []
    for a, b in itertools.combinations(names, 2):
        both = [r for r in done if a in _swept(r) and b in _swept(r)]
        groups = group_by(both, lambda r: (r.planner, r.plant))
        if not groups:
            continue
        fig = _figure(4.2 * len(groups), 7.0)
        axes = fig.subplots(2, len(groups), squeeze=False)
        for col, ((planner, plant), group) in enumerate(groups.items()):
            xs, ys, success, d_min = _grid(group, a, b)
            for row, (data, label, cmap, vmax) in enumerate(
                (
                    (success, "success rate", "viridis", 1.0),
                    (d_min, "mean D_min [m]", "magma", None),
                )
            ):
                ax = axes[row][col]
                image = ax.imshow(
                    data, origin="lower", cmap=cmap, vmin=0.0, vmax=vmax, aspect="auto"
                )
                ax.set_xticks(range(len(xs)), [f"{x:g}" for x in xs])
                ax.set_yticks(range(len(ys)), [f"{y:g}" for y in ys])
                ax.set_xlabel(a)
                ax.set_ylabel(b)
                ax.set_title(f"{planner} / {plant}: {label}", fontsize=9)
                for (i, j), value in np.ndenumerate(data):
                    if np.isfinite(value):
                        ax.text(
                            j, i, f"{value:.2f}", ha="center", va="center", fontsize=7, color="w"
                        )
                fig.colorbar(image, ax=ax, shrink=0.8)
        fig.tight_layout()
        path = folder / f"heatmap_{a}_{b}.png"
        save_figure(fig, path, 110)
        written.append(path)
    return written


def deviation_cdf(records: Sequence[RunRecord], path: Path) -> Path | None:
    """Empirical CDF of the Fréchet distance [m] of physics runs to their ideal twins.

    Log-scaled distance axis: most runs deviate by centimetres, a few by metres (the
    physics run passed an obstacle on the other side), and both must stay visible.
    """
    done = [r for r in _done(records) if math.isfinite(r.frechet_to_ideal_m)]
    if not done:
        return None
    fig = _figure(6.4, 4.0)
    ax = fig.subplots()
    for (planner, plant), group in group_by(done, lambda r: (r.planner, r.plant)).items():
        values = np.sort([max(r.frechet_to_ideal_m, 1e-4) for r in group])
        share = np.arange(1, values.size + 1) / values.size
        ax.step(values, share, where="post", label=f"{planner} / {plant} (n = {values.size})")
    ax.set_xscale("log")
    ax.set_xlabel("discrete Fréchet distance to the ideal path [m]")
    ax.set_ylabel("share of runs at or below")
    ax.set_ylim(0.0, 1.02)
    ax.grid(alpha=0.3, which="both")
    ax.legend()
    fig.tight_layout()
    save_figure(fig, path, 120)
    return path


def write_figures(records: Sequence[RunRecord], folder: Path) -> list[Path]:
    """All batch figures into ``folder`` (created); returns the files written."""
    out: list[Path] = []
    for made in (
        success_vs_obstacles(records, folder / "success_vs_obstacles.png"),
        deviation_cdf(records, folder / "deviation_frechet_cdf.png"),
    ):
        if made is not None:
            out.append(made)
    out += sweep_heatmaps(records, folder)
    return out
