"""Heatmaps of the validation envelope: agreement and Fréchet, setting × scene.

Built on :class:`matplotlib.figure.Figure` with the Agg canvas, like the other figures.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.colors import LogNorm, Normalize
from matplotlib.figure import Figure

from iapf.report.figures_style import save_figure

if TYPE_CHECKING:
    from iapf.analysis.agreement import EnvelopeCell


def write_heatmaps(cells: Sequence[EnvelopeCell], out: Path) -> dict[str, Path]:
    """One PNG per planner: per physics engine, the verdict against the ideal run (green
    agrees, yellow a tie, red not) and the Fréchet distance [m], rows = settings,
    columns = scenes."""
    files = {}
    for planner in sorted({c.planner for c in cells}):
        mine = [c for c in cells if c.planner == planner and c.reference == "kinematic"]
        rows = sorted({(c.axis, c.value) for c in mine}, key=lambda k: (k[0] != "default", k))
        envs = sorted({c.env for c in mine})
        engines = sorted({c.other for c in mine})
        fig = Figure(figsize=(3.2 * 2 * len(engines), 0.35 * len(rows) + 1.5))
        FigureCanvasAgg(fig)
        axes = np.atleast_1d(fig.subplots(1, 2 * len(engines)))
        labels = ["default" if a == "default" else f"{a}={v:g}" for a, v in rows]
        for k, engine in enumerate(engines):
            agree = np.full((len(rows), len(envs)), np.nan)
            frechet = np.full((len(rows), len(envs)), np.nan)
            for c in mine:
                if c.other == engine:
                    i, j = rows.index((c.axis, c.value)), envs.index(c.env)
                    agree[i, j] = 1.0 if c.agrees else 0.5 if c.agreement == "tie" else 0.0
                    frechet[i, j] = c.frechet_m if not math.isnan(c.frechet_m) else np.nan
            for ax, data, title, cmap, norm in (
                (
                    axes[2 * k],
                    agree,
                    f"{engine}: agrees (yellow: tie)",
                    "RdYlGn",
                    Normalize(0.0, 1.0),
                ),
                (
                    axes[2 * k + 1],
                    np.maximum(frechet, 1e-3),
                    f"{engine}: Fréchet [m]",
                    "viridis",
                    LogNorm(1e-3, 10.0),
                ),
            ):
                image = ax.imshow(data, cmap=cmap, norm=norm, aspect="auto")
                ax.set_xticks(range(len(envs)), envs, fontsize=7)
                ax.set_yticks(range(len(rows)), labels if ax is axes[0] else [""] * len(rows))
                ax.tick_params(axis="y", labelsize=7)
                ax.set_title(title, fontsize=8)
                if isinstance(norm, LogNorm):
                    fig.colorbar(image, ax=ax, fraction=0.05)
        fig.suptitle(f"{planner}: physics against the ideal run", fontsize=9)
        fig.tight_layout()
        path = out / f"envelope_{planner}.png"
        save_figure(fig, path, 120)
        files[f"heatmap_{planner}"] = path
    return files
