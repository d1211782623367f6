"""Animations of a run: obstacles moving, the robot's footprint, heading, force and trail.

One run draws one robot; an ideal run and its physics twin draw both robots over each
other, with the time-aligned deviation beneath; recorded camera frames of the physics
plant (:mod:`iapf.report.recorder`) appear beside the map. Each frame is drawn on a
:class:`matplotlib.figure.Figure` with its own Agg canvas (never ``pyplot``) and the
frames are encoded by library encoders: an animated GIF by Pillow (imageio's GIF
backend, called directly to share one palette) and, when the ffmpeg binary of
imageio-ffmpeg can be used, an MP4 (H.264) through imageio.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, cast

import numpy as np
from matplotlib.artist import Artist
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.image import AxesImage
from matplotlib.lines import Line2D
from matplotlib.patches import Circle, FancyArrowPatch
from matplotlib.text import Text
from numpy.typing import NDArray
from pydantic.dataclasses import dataclass as pdataclass

from iapf.analysis.deviation import time_aligned_deviation
from iapf.core.outfile import replacing
from iapf.core.params import STRICT, param
from iapf.core.planning import ForcePlanner, ObstacleView
from iapf.report.figures_style import plain, plant_style
from iapf.report.recorder import CameraFrames
from iapf.report.video import write_gif as write_gif
from iapf.report.video import write_mp4
from iapf.sim.laser_sight import ScanLog
from iapf.sim.loop import RunResult, Trajectory
from iapf.sim.registry import make_planner
from iapf.world.motion import ObstacleMotion
from iapf.world.scenario import Scenario

logger = logging.getLogger(__name__)

#: Line width of each robot: the ideal one wide and faint under the physics one, so both
#: show where they coincide.
_WIDTH = {"kinematic": 3.5}
_OBSTACLE = "0.35"
_SCAN = "tab:cyan"


@pdataclass(frozen=True, config=STRICT)
class AnimationSettings:
    """Bounds on an animation's length and size."""

    max_frames: int = param(90, "1", "Frames at most, spread evenly over the run", ge=2, le=600)
    fps: float = param(10.0, "1/s", "Playback rate of the GIF and the MP4", gt=0, le=60)
    width_in: float = param(8.0, "in", "Figure width (pixels = width_in x dpi)", gt=1, le=20)
    height_in: float = param(6.0, "in", "Figure height", gt=1, le=20)
    dpi: int = param(
        80, "1/in", "Pixels per inch (8 x 6 in at 80 dpi is 640 x 480 px)", ge=40, le=200
    )
    mp4: bool = param(True, "1", "Also write an MP4 when the ffmpeg encoder runs")


@dataclass(frozen=True)
class _Robot:
    """The artists of one robot, updated every frame."""

    run: RunResult
    planner: ForcePlanner | None
    trail: Line2D
    body: Circle
    heading: Line2D
    force: FancyArrowPatch


def frame_times(runs: Sequence[RunResult], count: int) -> NDArray[np.float64]:
    """Simulated instants of the frames [s], shape (F,), F <= ``count``.

    Evenly spaced from 0 to the end of the longest run, never more than the runs
    have samples. Camera frames, fewer and costlier, are shown at each instant as
    the latest one taken (:meth:`CameraFrames.at`).
    """
    end = max(float(r.trajectory.t[-1]) for r in runs)
    samples = max(len(r.trajectory.t) for r in runs)
    return np.linspace(0.0, end, max(2, min(count, samples)))


def _index(traj: Trajectory, t: float) -> int:
    """The last sample at or before ``t`` (the robot rests at its final pose after)."""
    return max(0, int(np.searchsorted(traj.t, t + 1e-9, side="right")) - 1)


def _bounds(scenario: Scenario, runs: Sequence[RunResult]) -> tuple[float, float, float, float]:
    xs = [scenario.goal.x] + [
        float(v) for r in runs for v in (r.trajectory.x.min(), r.trajectory.x.max())
    ]
    ys = [scenario.goal.y] + [
        float(v) for r in runs for v in (r.trajectory.y.min(), r.trajectory.y.max())
    ]
    for r in runs:
        obs = r.trajectory.obstacles
        if obs.size:
            xs += [float(obs[..., 0].min()), float(obs[..., 0].max())]
            ys += [float(obs[..., 1].min()), float(obs[..., 1].max())]
    pad = 1.0 + max((o.radius for o in scenario.obstacles), default=0.0)
    return min(xs) - pad, max(xs) + pad, min(ys) - pad, max(ys) + pad


def _robot(ax: Axes, scenario: Scenario, run: RunResult, radius: float) -> _Robot:
    colour, label = plant_style(run.plant)
    width = _WIDTH.get(run.plant, 1.5)
    alpha = 0.55 if run.plant in _WIDTH else 1.0
    style = "-" if run.plant in _WIDTH else "--"
    (trail,) = ax.plot(
        [], [], style, color=colour, lw=width, alpha=alpha, label=f"{label}: {run.reason.value}"
    )
    body = Circle((0.0, 0.0), radius, fill=False, ec=colour, lw=width, alpha=alpha)
    ax.add_patch(body)
    (heading,) = ax.plot([], [], "-", color=colour, lw=width + 0.5, alpha=alpha)
    force = FancyArrowPatch(
        (0.0, 0.0), (0.0, 0.0), arrowstyle="-|>", mutation_scale=10, color="tab:red", lw=1.2
    )
    ax.add_patch(force)
    built = make_planner(run.planner, scenario)
    planner = built if built.output == "force" else None  # a command planner has no field
    return _Robot(run, cast(ForcePlanner | None, planner), trail, body, heading, force)


def _update_robot(art: _Robot, scenario: Scenario, t: float, arrow_m: float) -> None:
    """Move one robot's artists to its pose at ``t`` and point the force arrow."""
    tr = art.run.trajectory
    i = _index(tr, t)
    x, y, th = float(tr.x[i]), float(tr.y[i]), float(tr.theta[i])
    art.trail.set_data(tr.x[: i + 1], tr.y[: i + 1])
    art.body.set_center((x, y))
    r = art.body.radius
    art.heading.set_data([x, x + r * math.cos(th)], [y, y + r * math.sin(th)])
    if art.planner is None:
        art.force.set_positions((x, y), (x, y))
        return
    # Under sensing: lidar the planner saw what perception showed it, not the truth.
    log = art.run.scans
    k = None if log is None else log.index_at(float(tr.t[i]))
    if log is not None:
        view = log.views[k] if k is not None else ObstacleView((), (), ())
    else:
        view = scenario.motion.view(float(tr.t[i]))
    fx, fy = art.planner.force(x, y, (scenario.goal.x, scenario.goal.y), view)
    norm = math.hypot(fx, fy)
    # Direction only: |F| spans orders of magnitude near obstacles, a length would hide it.
    ux, uy = (fx / norm, fy / norm) if norm > 0 and math.isfinite(norm) else (0.0, 0.0)
    art.force.set_positions((x, y), (x + arrow_m * ux, y + arrow_m * uy))


class _Scene:
    """The figure: map (with camera beside it) and deviation beneath, and its artists."""

    def __init__(
        self,
        scenario: Scenario,
        runs: Sequence[RunResult],
        frames: CameraFrames | None,
        s: AnimationSettings,
    ) -> None:
        self.fig = Figure(figsize=(s.width_in, s.height_in), dpi=s.dpi, layout="constrained")
        self.canvas = FigureCanvasAgg(self.fig)
        pair = len(runs) >= 2
        grid = self.fig.add_gridspec(
            2 if pair else 1, 2 if frames is not None else 1, height_ratios=(3, 1) if pair else None
        )
        self.map = self.fig.add_subplot(grid[0, 0])
        self.camera = self.fig.add_subplot(grid[0, 1]) if frames is not None else None
        self.frames = frames
        self.scenario = scenario
        self.motion = ObstacleMotion.of(
            [o.centre for o in scenario.obstacles],
            [o.velocity for o in scenario.obstacles],
            [o.radius for o in scenario.obstacles],
        )
        x0, x1, y0, y1 = _bounds(scenario, runs)
        self.map.set_xlim(x0, x1)
        self.map.set_ylim(y0, y1)
        self.map.set_aspect("equal", adjustable="box")
        self.map.set_xlabel("x [m]")
        self.map.set_ylabel("y [m]")
        self.map.plot(scenario.goal.x, scenario.goal.y, "*", color="k", ms=10, label="goal")
        self.obstacles = [
            Circle(o.centre, o.radius, color=_OBSTACLE, alpha=0.8) for o in scenario.obstacles
        ]
        for c in self.obstacles:
            self.map.add_patch(c)
        radius = scenario.robot.footprint_radius
        self.arrow_m = max(0.5, 0.06 * max(x1 - x0, y1 - y0))
        self.robots = [_robot(self.map, scenario, r, radius) for r in runs]
        self.map.plot([], [], "-", color="tab:red", label="force direction")
        self.log = next((r.scans for r in reversed(runs) if r.scans is not None), None)
        self.returns: Line2D | None = None
        self.perceived: Line2D | None = None
        if self.log is not None:  # the laser's returns and what perception made of them
            (self.returns,) = self.map.plot(
                [], [], ".", color=_SCAN, ms=1.5, ls="none", label="laser returns"
            )
            (self.perceived,) = self.map.plot(
                [], [], "-", color=_SCAN, lw=0.8, label="obstacles perceived"
            )
        self.map.legend(loc="upper left", fontsize=7)
        first = runs[0]
        self.map.set_title(plain(f"{first.scenario} / {first.planner}"))
        self.clock = self.map.text(0.98, 0.02, "", transform=self.map.transAxes, ha="right")
        self.image: AxesImage | None = None
        self.shot: Text | None = None
        if self.camera is not None:
            assert frames is not None
            self.camera.set_axis_off()
            camera_plant = plant_style(runs[-1].plant)[1].removeprefix("physics ").strip("()")
            self.camera.set_title(f"{camera_plant} camera (the simulated robot)", fontsize=9)
            self.image = self.camera.imshow(frames.images[0], interpolation="nearest")
            # The camera's own instant: its frames are fewer than the map's.
            self.shot = self.camera.text(
                0.98, 0.02, "", transform=self.camera.transAxes, ha="right", fontsize=8
            )
        self._background: Any = None
        self.cursor: Line2D | None = None
        if pair:
            self._deviation(self.fig.add_subplot(grid[1, :]), runs)

    def _deviation(self, ax: Axes, runs: Sequence[RunResult]) -> None:
        a = runs[0].trajectory  # the ideal run; each physics run against it
        for run in runs[1:]:
            b = run.trajectory
            t, gap = time_aligned_deviation(a.t, a.xy, b.t, b.xy)
            colour, label = plant_style(run.plant)
            ax.plot(t, gap, color=colour, lw=1.2, label=label)
        ax.legend(loc="upper left", fontsize=7)
        ax.set_xlabel("t [s]")
        ax.set_ylabel("|q_physics − q_ideal| [m]", fontsize=8)
        ax.grid(True, lw=0.4, alpha=0.5)
        ax.set_xlim(0.0, max(float(r.trajectory.t[-1]) for r in runs))
        self.cursor = ax.axvline(0.0, color="k", lw=0.8)

    def _scan(self, log: ScanLog, t: float) -> None:
        """The latest logged scan at ``t``: its returns, and the perceived circles."""
        assert self.returns is not None
        assert self.perceived is not None
        k = log.index_at(t)
        if k is None:
            self.returns.set_data([], [])
            self.perceived.set_data([], [])
            return
        pts = log.points[k]
        self.returns.set_data(pts[:, 0], pts[:, 1])
        view = log.views[k]
        ring = np.linspace(0.0, 2.0 * math.pi, 25)
        xs, ys = [], []
        for (cx, cy), r in zip(view.centres, view.radii, strict=True):
            xs += [*(cx + r * np.cos(ring)), math.nan]
            ys += [*(cy + r * np.sin(ring)), math.nan]
        self.perceived.set_data(xs, ys)

    def _moving(self) -> list[Artist]:
        """The artists redrawn every frame."""
        moving: list[Artist] = [*self.obstacles, self.clock]
        moving += [a for a in (self.returns, self.perceived) if a is not None]
        for art in self.robots:
            moving += [art.trail, art.body, art.heading, art.force]
        moving += [a for a in (self.cursor, self.image, self.shot) if a is not None]
        return moving

    def draw(self, t: float) -> NDArray[np.uint8]:
        """The RGB image of the scene at ``t`` [s], shape (H, W, 3)."""
        centres = self.motion.positions(t)
        for k, circle in enumerate(self.obstacles):
            circle.set_center((float(centres[k, 0]), float(centres[k, 1])))
        for art in self.robots:
            _update_robot(art, self.scenario, t, self.arrow_m)
        self.clock.set_text(f"t = {t:5.1f} s")
        if self.log is not None:
            self._scan(self.log, t)
        if self.cursor is not None:
            self.cursor.set_xdata([t, t])
        if self.image is not None and self.shot is not None and self.frames is not None:
            index = self.frames.index_at(t)
            self.image.set_data(self.frames.images[index])
            self.shot.set_text(f"frame at t = {self.frames.t[index]:5.1f} s")
        moving = self._moving()
        if self._background is None:
            # Blitting: everything that does not move is drawn (and laid out) once.
            for artist in moving:
                artist.set_animated(True)
            self.canvas.draw()  # type: ignore[no-untyped-call]  # matplotlib's Agg has no stubs
            self.fig.set_layout_engine("none")
            self._background = self.canvas.copy_from_bbox(self.fig.bbox)  # type: ignore[no-untyped-call]
        else:
            self.canvas.restore_region(self._background)  # type: ignore[no-untyped-call]
        for artist in moving:
            self.fig.draw_artist(artist)
        rgba = np.asarray(self.canvas.buffer_rgba())  # type: ignore[no-untyped-call]
        return np.ascontiguousarray(rgba[:, :, :3], dtype=np.uint8)


def render_frames(
    scenario: Scenario,
    runs: Sequence[RunResult],
    frames: CameraFrames | None = None,
    settings: AnimationSettings | None = None,
) -> NDArray[np.uint8]:
    """Every frame of the animation of ``runs`` (one run, or ideal then the physics runs).

    Parameters
    ----------
    scenario
        The scenario the runs share (obstacles, goal, robot footprint).
    runs
        One run, or up to three runs of the same scenario and planner on different
        plants, the ideal one first: every robot is drawn, each labelled by its plant,
        and each physics run's deviation from the ideal one over time goes beneath.
    frames
        Camera frames of the physics run, drawn beside the map.
    settings
        Frame count and size bounds.

    Returns
    -------
    NDArray[np.uint8]
        Shape (F, H, W, 3) with F <= ``settings.max_frames``.
    """
    s = settings or AnimationSettings()
    if not 1 <= len(runs) <= 3:
        raise ValueError(f"an animation draws one to three runs, got {len(runs)}")
    scene = _Scene(scenario, runs, frames, s)
    return np.stack([scene.draw(float(t)) for t in frame_times(runs, s.max_frames)])


def write_animation(
    path: Path,
    scenario: Scenario,
    runs: Sequence[RunResult],
    frames: CameraFrames | None = None,
    settings: AnimationSettings | None = None,
) -> list[Path]:
    """Write ``path`` (a ``.gif``) and, if the encoder runs, the MP4 beside it.

    See :func:`render_frames` for the parameters. Returns the files written.
    """
    s = settings or AnimationSettings()
    images = render_frames(scenario, runs, frames, s)
    path.parent.mkdir(parents=True, exist_ok=True)
    write_gif(path, images, s.fps)
    written = [path]
    if s.mp4:
        mp4 = path.with_suffix(".mp4")
        try:
            # 640 x 480 px divide by 16, so the encoder does not resize the frames.
            with replacing(mp4) as fresh:
                write_mp4(fresh, images, s.fps)
            written.append(mp4)
        except Exception as exc:  # an absent or broken ffmpeg costs the MP4, not the GIF
            logger.warning("no MP4 written (%s); the GIF is %s", exc, path)
    return written


def ideal_twin(scenario: Scenario, physics: RunResult) -> RunResult:
    """The kinematic run of the same scenario and planner, to draw beside ``physics``."""
    from iapf.sim.loop import simulate
    from iapf.sim.plant import KinematicPlant

    return simulate(scenario, physics.planner, KinematicPlant())


def animate_run(
    out: Path,
    scenario: Scenario,
    result: RunResult,
    frames: CameraFrames | None = None,
    settings: AnimationSettings | None = None,
) -> list[Path]:
    """``out/animation.gif`` (and ``.mp4``) of one run.

    A physics run is drawn over its ideal twin, which this makes (:func:`ideal_twin`);
    ``frames`` are the physics plant's camera frames, if recorded.
    """
    runs = [result] if result.plant == "kinematic" else [ideal_twin(scenario, result), result]
    return write_animation(out / "animation.gif", scenario, runs, frames, settings)


def _animate_job(job: tuple[Path, Path, list[RunResult]]) -> list[Path]:
    """One animation in a worker process: (GIF path, scenario file, runs)."""
    from iapf.world.scenario import load_scenario

    path, scenario_file, runs = job
    return write_animation(path, load_scenario(scenario_file), runs)


def write_evaluation_animations(
    jobs: Sequence[tuple[Path, Path, Sequence[RunResult]]], *, workers: int = 1
) -> list[Path]:
    """Animations of an evaluation: one GIF (+ MP4) per ``(path, scenario file, runs)``.

    Each shows the runs given (the ideal and the physics run of one planner in one
    scene), drawn from the results in memory; no run is repeated. With ``workers`` > 1
    the animations are drawn in that many processes.
    """
    todo = [(path, file, list(runs)) for path, file, runs in jobs]
    if workers <= 1 or len(todo) <= 1:
        return [p for job in todo for p in _animate_job(job)]
    from concurrent.futures import ProcessPoolExecutor
    from multiprocessing import get_context

    with ProcessPoolExecutor(max_workers=workers, mp_context=get_context("spawn")) as pool:
        return [p for made in pool.map(_animate_job, todo) for p in made]
