"""Field maps: contours of one planner's potential, force directions and the field's traps.

Artists carry a ``gid``: ``"obstacle"``, ``"influence"`` (an obstacle's influence radius),
``"minimum"`` and ``"stationary"`` (critical points of the field).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib import patheffects
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Circle

from iapf.analysis.minima import MinimaReport, field_grid, scene_minima
from iapf.analysis.stationary_search import field_planner
from iapf.report.figures_style import (
    DPI,
    OBSTACLE_COLOUR,
    new_figure,
    plain,
    planner_style,
    save_png,
)
from iapf.world.scenario import Scenario


def _display_potential(u: np.ndarray) -> tuple[np.ndarray, str]:
    """``log10(1 + U - U_min)``, clipped at its 99th percentile so cones don't swamp the map."""
    finite = np.isfinite(u)
    lo = float(np.min(u[finite])) if finite.any() else 0.0
    v = np.log10(1.0 + np.clip(np.where(finite, u, lo) - lo, 0.0, None))
    cap = float(np.percentile(v, 99.0))
    return np.minimum(v, cap), "log10(1 + U − U_min), clipped at the 99th percentile"


def field_map_figure(
    scenario: Scenario,
    planner_name: str,
    *,
    t: float = 0.0,
    minima: MinimaReport | None = None,
    resolution: float = 0.05,
    margin: float | None = None,
    arrows: int = 30,
) -> Figure:
    """Field map of one planner in one scene: contours of ``U``, force directions, traps.

    Parameters
    ----------
    scenario
        The scene; obstacles are placed at time ``t``.
    planner_name
        ``tapf``, ``iapf`` or ``iapf-literal`` (parameters from the scenario).
    t
        Time at which moving obstacles are placed [s].
    minima
        Critical points to mark; computed with :func:`iapf.analysis.minima.scene_minima` when
        None. Minima are marked ``M1, M2, ...``, other stationary points ``S1, ...``,
        in the report's order.
    resolution
        Grid step of the contours [m].
    margin
        Margin around the scene's bounding box [m] (default: the field's reach, see
        :func:`iapf.analysis.minima.field_reach`).
    arrows
        Roughly how many force arrows across the map's width.

    Returns
    -------
    Figure
        Not yet saved; one map axes and a colour bar.
    """
    planner = field_planner(planner_name, scenario)
    goal = (scenario.goal.x, scenario.goal.y)
    centres = scenario.obstacle_positions(t)
    if minima is None:
        minima = scene_minima(scenario, planner, t=t, resolution=resolution, margin=margin)
    bounds = minima.bounds  # the map shows the area searched for minima
    grid = field_grid(planner, goal, centres, bounds, resolution)

    width = 7.5
    span_x, span_y = bounds[1] - bounds[0], bounds[3] - bounds[2]
    height = min(9.0, max(3.0, width * span_y / span_x * 0.92 + 0.9))
    fig = new_figure(width, height)
    ax = fig.add_subplot()

    shown, label = _display_potential(grid.potential)
    filled = ax.contourf(grid.xs, grid.ys, shown, levels=24, cmap="viridis")
    ax.contour(grid.xs, grid.ys, shown, levels=12, colors="k", linewidths=0.3, alpha=0.35)
    bar = fig.colorbar(filled, ax=ax, shrink=0.9, pad=0.01)
    bar.set_label(label, fontsize=7)
    bar.ax.tick_params(labelsize=6)

    stride = max(1, len(grid.xs) // max(1, arrows))
    f = grid.force[::stride, ::stride]
    norm = np.hypot(f[..., 0], f[..., 1])
    unit = f / np.where(norm > 0.0, norm, 1.0)[..., None]
    ax.quiver(
        grid.xs[::stride],
        grid.ys[::stride],
        unit[..., 0],
        unit[..., 1],
        color="white",
        alpha=0.7,
        pivot="mid",
        scale=1.0 / (0.7 * stride * grid.spacing),
        scale_units="xy",
        width=0.0022,
        headwidth=4,
    )

    influence = getattr(getattr(planner, "params", None), "r", None)
    for k, ((cx, cy), obs) in enumerate(zip(centres, scenario.obstacles, strict=True)):
        first = k == 0  # one legend entry per kind of circle
        ax.add_patch(
            Circle(
                (cx, cy),
                obs.radius,
                color=OBSTACLE_COLOUR,
                alpha=0.95,
                gid="obstacle",
                label="obstacle" if first else None,
            )
        )
        if isinstance(influence, int | float):
            ax.add_patch(
                Circle(
                    (cx, cy),
                    float(influence),
                    fill=False,
                    ls="--",
                    lw=0.7,
                    ec="w",
                    gid="influence",
                    label=f"influence radius r = {float(influence):g} m" if first else None,
                )
            )
    tol = scenario.controller.goal_tolerance
    ax.add_patch(Circle(goal, tol, fill=False, lw=0.8, ec="gold"))
    ax.plot(*goal, marker="*", ms=13, color="gold", mec="k", mew=0.6, ls="none", label="goal")
    ax.plot(
        scenario.start.x,
        scenario.start.y,
        marker="o",
        ms=7,
        color="w",
        mec="k",
        ls="none",
        label="start",
    )
    _mark_points(ax, minima)

    ax.set_xlim(bounds[0], bounds[1])
    ax.set_ylim(bounds[2], bounds[3])
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]", fontsize=8)
    ax.set_ylabel("y [m]", fontsize=8)
    ax.tick_params(labelsize=7)
    _, name = planner_style(planner.name, 0)
    ax.set_title(
        plain(f"{scenario.name}: {name} potential and force direction, t = {t:g} s"), fontsize=9
    )
    handles, labels = ax.get_legend_handles_labels()
    # The white influence circle would vanish on the legend's white: a grey dash instead.
    handles = [
        Line2D([], [], ls="--", lw=0.8, color="0.3") if h.get_gid() == "influence" else h
        for h in handles
    ]
    fig.legend(handles, labels, loc="outside lower center", ncols=3, fontsize=7)
    return fig


def _mark_points(ax: Axes, report: MinimaReport) -> None:
    """Minima as red crosses ``M1..``, other stationary points as orange diamonds ``S1..``."""
    groups = (
        (report.minima, "M", dict(marker="X", ms=10, color="red", mec="w", mew=0.8), "minimum"),
        (
            report.stationary,
            "S",
            dict(marker="D", ms=7, color="orange", mec="k", mew=0.6),
            "stationary",
        ),
    )
    for points, prefix, style, gid in groups:
        noun = "local minimum" if gid == "minimum" else "stationary point (not a minimum)"
        if not points:
            ax.plot([], [], ls="none", label=f"{noun}: none", **style)  # type: ignore[arg-type]
            continue
        xs = [p.x for p in points]
        ys = [p.y for p in points]
        ax.plot(xs, ys, ls="none", label=f"{noun} ({len(points)})", gid=gid, **style)  # type: ignore[arg-type]
        offset = (5, 5) if prefix == "M" else (5, -11)  # keep M and S labels apart
        for k, p in enumerate(points, start=1):
            ax.annotate(
                f"{prefix}{k}",
                (p.x, p.y),
                xytext=offset,
                textcoords="offset points",
                fontsize=7,
                color="w",
                fontweight="bold",
                path_effects=[patheffects.withStroke(linewidth=2, foreground="k")],
            )


def field_map(
    scenario: Scenario,
    planner_name: str,
    path: Path | str,
    *,
    t: float = 0.0,
    minima: MinimaReport | None = None,
    dpi: int = DPI,
) -> Path:
    """Save :func:`field_map_figure` as a PNG at ``path`` (parents created); returns the path."""
    fig = field_map_figure(scenario, planner_name, t=t, minima=minima)
    return save_png(fig, path, dpi)
