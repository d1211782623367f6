"""Ideal-vs-physics overlay: both paths over the obstacles, and the deviation over time.

Built on :class:`matplotlib.figure.Figure` with its own Agg canvas, never ``pyplot``,
so no global figure state is created. Artists carry a ``gid`` for tests and
callers: ``"ideal"`` and ``"physics"`` (the two paths), ``"obstacle"`` (one circle per
obstacle and drawn instant) and ``"deviation"`` (the time-aligned position error).
"""

from __future__ import annotations

import logging
import math
from pathlib import Path

import numpy as np
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.patches import Circle

from iapf.analysis.deviation import compare_runs, time_aligned_deviation
from iapf.core.outfile import open_binary_output
from iapf.report.figures_style import plain, plant_style
from iapf.sim.loop import RunResult
from iapf.world.scenario import Scenario, resolve_scenario

logger = logging.getLogger(__name__)

#: Resolution of saved figures [dots per inch].
DPI = 120
_OBSTACLE = "0.35"


def _scenario_of(ideal: RunResult, scenario: Scenario | None) -> Scenario | None:
    """``scenario`` if given, else the bundled scenario of the run's name (or None)."""
    if scenario is not None:
        return scenario
    try:
        return resolve_scenario(ideal.scenario)
    except Exception:  # a custom scenario not on disk: draw obstacle centres only
        logger.warning("scenario %r not found; obstacles drawn without radius", ideal.scenario)
        return None


def _draw_obstacles(ax: Axes, run: RunResult, radii: list[float] | None) -> None:
    """Each obstacle at the start and, if it moves, at the end of the run (faded)."""
    centres = run.trajectory.obstacles  # (S+1, K, 2)
    for k in range(centres.shape[1]):
        track = centres[:, k, :]
        moving = bool(np.any(track[-1] != track[0]))
        instants = (0, -1) if moving else (0,)
        for i, idx in enumerate(instants):
            alpha = 0.85 if i == len(instants) - 1 else 0.3
            centre = (float(track[idx, 0]), float(track[idx, 1]))
            if radii is None:
                ax.plot(*centre, "x", color=_OBSTACLE, gid="obstacle")
            else:
                circle = Circle(centre, radii[k], color=_OBSTACLE, alpha=alpha, gid="obstacle")
                ax.add_patch(circle)
        if moving:
            ax.plot(track[:, 0], track[:, 1], ls=":", lw=0.8, color=_OBSTACLE)


def overlay_figure_obj(
    ideal: RunResult, physics: RunResult, scenario: Scenario | None = None
) -> Figure:
    """The overlay as a :class:`~matplotlib.figure.Figure` (see :func:`overlay_figure`)."""
    fig = Figure(figsize=(10.0, 4.2), layout="constrained")
    FigureCanvasAgg(fig)
    paths, dev_ax = fig.subplots(1, 2, width_ratios=(1.6, 1.0))
    known = _scenario_of(ideal, scenario)
    _draw_obstacles(paths, ideal, None if known is None else [o.radius for o in known.obstacles])
    # The ideal path wide and under, the physics path thin and dashed on top: where
    # they coincide (most of the way) both stay visible.
    styles = (
        (ideal, plant_style(ideal.plant), "ideal", 3.0, "-"),
        (physics, plant_style(physics.plant), "physics", 1.2, "--"),
    )
    for run, (colour, label), gid, width, dash in styles:
        xy = run.trajectory.xy
        text = f"{label}: {run.reason.value}"
        paths.plot(xy[:, 0], xy[:, 1], dash, color=colour, lw=width, label=text, gid=gid)
    start = ideal.trajectory.xy[0]
    paths.plot(*start, "o", color="k", ms=4, label="start")
    if known is not None:
        paths.plot(known.goal.x, known.goal.y, "*", color="k", ms=8, label="goal")
    paths.set_aspect("equal", adjustable="datalim")
    paths.set_xlabel("x [m]")
    paths.set_ylabel("y [m]")
    paths.legend(loc="best", fontsize=7)
    diff = compare_runs(ideal, physics)
    paths.set_title(plain(f"{ideal.scenario} / {ideal.planner}: Fréchet {diff.frechet_m:.3f} m"))
    t, gap = time_aligned_deviation(
        ideal.trajectory.t, ideal.trajectory.xy, physics.trajectory.t, physics.trajectory.xy
    )
    dev_ax.plot(t, gap, color="tab:purple", lw=1.2, gid="deviation")
    dev_ax.set_xlabel("t [s]")
    dev_ax.set_ylabel("|q_physics − q_ideal| [m]")
    dev_ax.set_title(f"time-aligned deviation, RMS {diff.rms_m:.3f} m")
    dev_ax.grid(True, lw=0.4, alpha=0.5)
    if math.isfinite(diff.frechet_m):
        dev_ax.axhline(diff.frechet_m, color="0.4", ls="--", lw=0.8, label="Fréchet")
        dev_ax.legend(loc="best", fontsize=7)
    return fig


def overlay_figure(
    ideal: RunResult, physics: RunResult, path: Path | str, *, scenario: Scenario | None = None
) -> Path:
    """Save the ideal-vs-physics overlay of one environment and planner as a PNG.

    Left: both paths [m] over the obstacles drawn at their radius (moving ones at the
    start, faded, and at the end of the run, with their track). Right: the
    time-aligned distance between the two robots [m] over time [s].

    Parameters
    ----------
    ideal, physics
        Runs of the same scenario and planner on the kinematic and the bullet plant.
    path
        Output PNG.
    scenario
        Supplies the obstacle radii; if omitted, the bundled scenario named
        ``ideal.scenario`` is loaded.

    Returns
    -------
    Path
        The written file.
    """
    fig = overlay_figure_obj(ideal, physics, scenario)
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    with open_binary_output(out) as handle:
        fig.savefig(handle, dpi=DPI, format="png")
    return out
