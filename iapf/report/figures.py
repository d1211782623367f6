"""Figures: the paper's Figure 4 (paths per environment) and field maps (contours of one
planner's potential, force directions and the field's traps).

Built on :class:`matplotlib.figure.Figure` with the Agg canvas, never ``pyplot``,
so no global figure state is created or leaked and any backend setting is ignored.
Each public figure comes in two forms: ``*_figure(...) -> Figure`` (for tests and
for callers that add to it) and a function that saves a PNG and returns its path.

Artists carry a ``gid`` so tests and callers can find them: ``"path"`` (one line
per run), ``"obstacle"`` (one circle per obstacle and drawn instant),
``"influence"`` (an obstacle's influence radius), ``"minimum"`` and
``"stationary"`` (critical points of the field).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
from matplotlib import patheffects
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Circle

from iapf.analysis.minima import Bounds, MinimaReport, field_grid, scene_bounds, scene_minima
from iapf.analysis.stationary_search import field_planner
from iapf.report.figures_style import (
    DPI,
    OBSTACLE_COLOUR,
    new_figure,
    plain,
    planner_style,
    save_png,
)
from iapf.sim.loop import RunResult
from iapf.world.scenario import Scenario, resolve_scenario

__all__ = ["DPI", "field_map", "field_map_figure", "figure4", "figure4_figure"]

_PANEL_WIDTH = 4.2  # inches per Figure 4 panel
_PANEL_EXTRA_HEIGHT = 0.55  # inches per panel for title and axis labels


def _scenario_for(
    name: str, scenarios: Mapping[str, Scenario] | None, runs: Sequence[RunResult]
) -> Scenario:
    """The scenario behind a panel: given, else resolved by name (bundled or a path)."""
    if scenarios is not None and name in scenarios:
        return scenarios[name]
    if scenarios is not None and runs and runs[0].scenario in scenarios:
        return scenarios[runs[0].scenario]
    return resolve_scenario(runs[0].scenario if runs else name)


def _union(a: Bounds, b: Bounds) -> Bounds:
    return (min(a[0], b[0]), max(a[1], b[1]), min(a[2], b[2]), max(a[3], b[3]))


def _draw_obstacles(ax: Axes, scenario: Scenario, instants: Sequence[float]) -> None:
    """Static obstacles once; moving ones at each instant, faded toward the past."""
    at = scenario.motion.positions(instants)  # (instant, obstacle, xy) [m]
    for j, obs in enumerate(scenario.obstacles):
        if not obs.moving:
            ax.add_patch(
                Circle(obs.centre, obs.radius, color=OBSTACLE_COLOUR, alpha=0.85, gid="obstacle")
            )
            continue
        first, last = at[0, j], at[-1, j]
        ax.plot([first[0], last[0]], [first[1], last[1]], ls=":", lw=0.8, color=OBSTACLE_COLOUR)
        count = len(instants)
        for k, t in enumerate(instants):
            alpha = 0.2 + 0.65 * (k / (count - 1) if count > 1 else 1.0)
            centre = (float(at[k, j, 0]), float(at[k, j, 1]))
            ax.add_patch(
                Circle(centre, obs.radius, color=OBSTACLE_COLOUR, alpha=alpha, gid="obstacle")
            )
            above = k % 2 == 0  # alternate sides so close instants stay legible
            ax.annotate(
                f"{t:.0f} s",
                (centre[0], centre[1] + (obs.radius if above else -obs.radius)),
                xytext=(0, 2 if above else -2),
                textcoords="offset points",
                ha="center",
                va="bottom" if above else "top",
                fontsize=6,
                color="0.2",
            )


def _instants(scenario: Scenario, runs: Sequence[RunResult], count: int) -> list[float]:
    """Times [s] at which moving obstacles are drawn: evenly over the longest run.

    An instant is skipped when no obstacle has moved at least half its radius since
    the previous one drawn (slow obstacles would only stack circles and labels); the
    run's end is always drawn, so a moving obstacle shows at least two instants.
    """
    t_end = max((float(r.trajectory.t[-1]) for r in runs), default=0.0)
    motion = scenario.motion
    moving = motion.moving
    if not moving.any() or t_end <= 0.0 or count <= 1:
        return [0.0]
    kept = [0.0]
    radii = motion.radii[moving]
    for t in np.linspace(0.0, t_end, count)[1:]:
        step = motion.positions(t)[moving] - motion.positions(kept[-1])[moving]
        moved = float((np.hypot(step[:, 0], step[:, 1]) / radii).max())
        if moved >= 0.5:
            kept.append(float(t))
    if kept[-1] != t_end:
        kept.append(t_end)
    return kept


def _panel_bounds(scenario: Scenario, runs: Sequence[RunResult], times: Sequence[float]) -> Bounds:
    """Box holding the scene (obstacles at the first and last instant) and every path [m]."""
    bounds = scene_bounds(scenario, t=times[0], margin=0.6)
    bounds = _union(bounds, scene_bounds(scenario, t=times[-1], margin=0.6))
    for run in runs:
        xy = run.trajectory.xy
        x0, x1 = float(np.min(xy[:, 0])), float(np.max(xy[:, 0]))
        y0, y1 = float(np.min(xy[:, 1])), float(np.max(xy[:, 1]))
        bounds = _union(bounds, (x0 - 0.3, x1 + 0.3, y0 - 0.3, y1 + 0.3))
    # A band on top for the legend (about 0.035 of the width per entry at 6 pt).
    band = (0.035 * len(runs) + 0.03) * (bounds[1] - bounds[0]) if runs else 0.0
    return (bounds[0], bounds[1], bounds[2], bounds[3] + band)


def _aspect(bounds: Bounds) -> float:
    return (bounds[3] - bounds[2]) / (bounds[1] - bounds[0])


def _with_aspect(bounds: Bounds, aspect: float) -> Bounds:
    """``bounds`` grown about its centre to height/width = ``aspect``."""
    x0, x1, y0, y1 = bounds
    w, h = x1 - x0, y1 - y0
    if h < aspect * w:  # grow upward: the legend sits at the top
        grow = aspect * w - h
        return (x0, x1, y0 - 0.3 * grow, y1 + 0.7 * grow)
    grow = 0.5 * (h / aspect - w)
    return (x0 - grow, x1 + grow, y0, y1)


def _figure4_panel(
    ax: Axes,
    name: str,
    scenario: Scenario,
    runs: Sequence[RunResult],
    times: Sequence[float],
    bounds: Bounds,
) -> None:
    _draw_obstacles(ax, scenario, times)
    moving = len(times) > 1
    for i, run in enumerate(runs):
        colour, label = planner_style(run.planner, i)
        xy = run.trajectory.xy
        text = f"{label}: {run.reason!s}, E_rg {run.metrics.e_rg_m:.2f} m"
        ax.plot(xy[:, 0], xy[:, 1], color=colour, lw=1.4, label=text, gid="path")
        ax.plot(xy[-1, 0], xy[-1, 1], marker="x", ms=6, mew=1.5, color=colour, ls="none")
        if moving:  # where the robot was when the obstacles were drawn
            t = run.trajectory.t
            idx = np.searchsorted(t, [s for s in times if s <= t[-1]])
            idx = np.clip(idx, 0, len(t) - 1)
            ax.plot(xy[idx, 0], xy[idx, 1], "o", ms=3, color=colour, ls="none")
    start, goal = scenario.start, scenario.goal
    ax.plot(start.x, start.y, marker="o", ms=6, color="k", ls="none")
    ax.plot(goal.x, goal.y, marker="*", ms=11, color="gold", mec="k", mew=0.6, ls="none")
    ax.set_xlim(bounds[0], bounds[1])
    ax.set_ylim(bounds[2], bounds[3])
    ax.set_aspect("equal", adjustable="box")
    title = f"{name} ({scenario.problem})" if scenario.problem else name
    ax.set_title(plain(title), fontsize=9)
    ax.tick_params(labelsize=7)
    ax.set_xlabel("x [m]", fontsize=7)
    ax.set_ylabel("y [m]", fontsize=7)
    ax.grid(True, lw=0.3, alpha=0.5)
    if runs:  # in the band reserved above the scene (see _panel_bounds)
        ax.legend(loc="upper left", fontsize=6, framealpha=0.85, borderaxespad=0.3)


def figure4_figure(
    results: Mapping[str, Sequence[RunResult]],
    *,
    scenarios: Mapping[str, Scenario] | None = None,
    instants: int = 4,
) -> Figure:
    """The paper's Figure 4: every planner's path, one panel per environment.

    Parameters
    ----------
    results
        Runs per environment name (``"EN1"`` ...), in panel order; each run's
        planner gets its colour (TAPF red, IAPF blue, IAPF-literal green), and its
        legend entry names the termination reason and ``E_rg`` [m].
    scenarios
        The scenario of each environment (by key or by run's scenario name). Missing
        ones are resolved with :func:`iapf.world.scenario.resolve_scenario`.
    instants
        How many instants (evenly over the longest run) moving obstacles are drawn
        at, faded toward the past and labelled with the time [s].

    Returns
    -------
    Figure
        Not yet saved; one axes per environment.
    """
    names = list(results)
    count = max(1, len(names))
    ncols = min(3, count)
    nrows = math.ceil(count / ncols)
    panels = []
    for name in names:
        runs = results[name]
        scenario = _scenario_for(name, scenarios, runs)
        times = _instants(scenario, runs, instants)
        panels.append((name, scenario, runs, times, _panel_bounds(scenario, runs, times)))
    # One box shape for every panel, so rows line up; the figure is sized to fit it.
    aspect = max((_aspect(p[4]) for p in panels), default=0.5)
    aspect = min(max(aspect, 0.45), 0.8)
    height = nrows * (_PANEL_WIDTH * aspect + _PANEL_EXTRA_HEIGHT) + 0.6
    fig = new_figure(_PANEL_WIDTH * ncols, height)
    axes = fig.subplots(nrows, ncols, squeeze=False)
    for k, ax in enumerate(axes.flat):
        if k >= len(panels):
            ax.set_axis_off()
            continue
        name, scenario, runs, times, bounds = panels[k]
        _figure4_panel(ax, name, scenario, runs, times, _with_aspect(bounds, aspect))
    handles = [
        Line2D([], [], marker="o", color="k", ls="none", label="start"),
        Line2D([], [], marker="*", ms=10, color="gold", mec="k", ls="none", label="goal"),
        Line2D([], [], marker="x", color="0.3", ls="none", label="end of run"),
        Circle((0, 0), 1, color=OBSTACLE_COLOUR, label="obstacle (at its radius)"),
    ]
    fig.legend(handles=handles, loc="outside lower center", ncols=len(handles), fontsize=7)
    fig.suptitle("Trajectories of the planners in each environment", fontsize=10)
    return fig


def figure4(
    results: Mapping[str, Sequence[RunResult]],
    path: Path | str,
    *,
    scenarios: Mapping[str, Scenario] | None = None,
    instants: int = 4,
    dpi: int = DPI,
) -> Path:
    """Save :func:`figure4_figure` as a PNG at ``path`` (parents created); returns the path."""
    fig = figure4_figure(results, scenarios=scenarios, instants=instants)
    return save_png(fig, path, dpi)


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
