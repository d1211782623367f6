"""Run animations: bounded frames, the robots drawn where they are, GIF and MP4 on disk."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest
from numpy.typing import NDArray
from PIL import Image

from iapf.core.control import Command
from iapf.report.animation import (
    AnimationSettings,
    _Scene,
    animate_run,
    frame_times,
    render_frames,
    write_animation,
)
from iapf.report.recorder import CameraSettings, FrameRecorder
from iapf.sim.loop import simulate
from iapf.sim.plant import KinematicPlant
from iapf.world.scenario import Scenario, scenario_from_mapping

#: A short scene: one obstacle moving across the straight line to the goal.
SHORT: dict[str, Any] = {
    "name": "SHORT",
    "start": {"x": 0.0, "y": 0.0},
    "goal": {"x": 4.0, "y": 0.0},
    "obstacles": [{"centre": [2.0, 1.5], "radius": 0.3, "velocity": [0.0, -0.1]}],
    "simulation": {"dt": 0.05, "time_limit": 30.0},
}
SMALL = AnimationSettings(max_frames=12, width_in=4.0, height_in=3.0, dpi=80)


@pytest.fixture(scope="module")
def scene() -> Scenario:
    return scenario_from_mapping(SHORT)


class _PaintingPlant(KinematicPlant):
    """The ideal plant, with a camera that paints the simulated time into the image."""

    def render_frame(self, width: int = 320, height: int = 240) -> NDArray[np.uint8]:
        return np.full((height, width, 3), int(self.state.t * 10) % 256, dtype=np.uint8)


def test_recorder_keeps_frames_bounded_and_evenly_spaced(scene: Scenario) -> None:
    settings = CameraSettings(period_s=0.05, max_frames=10, width_px=32, height_px=24)
    recorder = FrameRecorder(_PaintingPlant(), settings)
    recorder.reset(scene)
    for _ in range(400):  # 20 s of steps at 0.05 s: 400 candidate frames
        recorder.step(Command(0.0, 0.0), 0.05)
    frames = recorder.frames()
    assert frames is not None
    assert 5 <= len(frames.t) <= 10
    assert frames.images.shape[1:] == (24, 32, 3)
    gaps = np.diff(frames.t)
    assert np.allclose(gaps, gaps[0]), gaps
    assert frames.t[-1] > 15.0  # the whole run is covered, not just its start
    # The image of each frame is the one taken at its time.
    assert int(frames.at(frames.t[3])[0, 0, 0]) == int(frames.t[3] * 10) % 256


def test_recorder_of_a_plant_without_camera_has_no_frames(scene: Scenario) -> None:
    recorder = FrameRecorder(KinematicPlant())
    result = simulate(scene, "iapf", recorder)
    assert result.plant == "kinematic"
    assert recorder.frames() is None


def test_recorder_passes_the_run_through_unchanged(scene: Scenario) -> None:
    plain = simulate(scene, "iapf", KinematicPlant())
    recorded = simulate(scene, "iapf", FrameRecorder(_PaintingPlant()))
    np.testing.assert_array_equal(plain.trajectory.xy, recorded.trajectory.xy)


def test_settings_refuse_unbounded_animations() -> None:
    with pytest.raises(ValueError, match="max_frames"):
        AnimationSettings(max_frames=100_000)
    with pytest.raises(ValueError, match="period_s"):
        CameraSettings(period_s=0.0)


def test_frame_count_is_bounded_and_spans_the_run(scene: Scenario) -> None:
    run = simulate(scene, "iapf", KinematicPlant())
    times = frame_times([run], 12)
    assert len(times) == 12
    assert times[0] == 0.0
    assert times[-1] == pytest.approx(run.trajectory.t[-1])
    assert len(frame_times([run], 100_000)) == len(run.trajectory.t)


def _pixel(axes: Any, height: int, x: float, y: float) -> tuple[int, int]:
    """Row and column of the data point (x, y) of ``axes`` in the rendered image."""
    px, py = axes.transData.transform((x, y))
    return round(height - py), round(px)


def _dark(image: NDArray[np.uint8], row: int, col: int) -> bool:
    """Some pixel within 2 px of (row, col) is drawn (not near white)."""
    return bool(image[row - 2 : row + 3, col - 2 : col + 3].min() < 200)


def test_the_robot_is_drawn_where_it_is(scene: Scenario) -> None:
    run = simulate(scene, "iapf", KinematicPlant())
    drawing = _Scene(scene, [run], None, SMALL)
    tr = run.trajectory
    i = len(tr.t) // 4
    start, quarter = drawing.draw(0.0), drawing.draw(float(tr.t[i]))
    row, col = _pixel(drawing.map, start.shape[0], float(tr.x[i]), float(tr.y[i]))
    assert _dark(quarter, row, col), "no robot where the run is at that instant"
    assert not _dark(start, row, col), "the robot is drawn there before it gets there"


def test_pair_draws_the_deviation_beneath_with_a_moving_cursor(scene: Scenario) -> None:
    run = simulate(scene, "iapf", KinematicPlant())
    assert render_frames(scene, [run, run], None, SMALL).shape == (12, 240, 320, 3)
    drawing = _Scene(scene, [run, run], None, SMALL)
    assert drawing.cursor is not None
    axes = drawing.cursor.axes
    t = 0.6 * float(run.trajectory.t[-1])
    early, late = drawing.draw(0.0), drawing.draw(t)
    low, high = axes.get_ylim()
    # Above the deviation curve (zero here: a run against itself).
    row, col = _pixel(axes, late.shape[0], t, low + 0.8 * (high - low))
    assert _dark(late, row, col)
    assert not _dark(early, row, col)


def test_write_animation_writes_a_looping_gif_and_an_mp4(tmp_path: Path, scene: Scenario) -> None:
    run = simulate(scene, "iapf", KinematicPlant())
    made = write_animation(tmp_path / "a" / "run.gif", scene, [run], None, SMALL)
    assert [p.name for p in made] == ["run.gif", "run.mp4"]
    with Image.open(made[0]) as gif:
        assert gif.size == (320, 240)
        assert gif.n_frames == 12
        assert gif.info.get("loop") == 0
    assert made[1].stat().st_size > 1000


@pytest.mark.physics
def test_bullet_animation_overlays_the_ideal_twin_and_the_camera(
    tmp_path: Path, scene: Scenario
) -> None:
    bullet = pytest.importorskip("iapf.physics.bullet_plant")
    recorder = FrameRecorder(bullet.BulletPlant(camera=True), CameraSettings(max_frames=8))
    try:
        physics = simulate(scene, "iapf", recorder)
    finally:
        recorder.close()
    frames = recorder.frames()
    assert frames is not None
    assert len(frames.t) <= 8
    made = animate_run(tmp_path, scene, physics, frames, SMALL)
    assert made[0] == tmp_path / "animation.gif"
    with Image.open(made[0]) as gif:
        gif.seek(gif.n_frames - 1)
        image = np.asarray(gif.convert("RGB"))
    # The camera panel on the right shows the rendered world, not a blank axes.
    right = image[20:140, 170:310]
    assert right.std() > 10


@pytest.mark.physics
def test_run_command_animates_a_bullet_run_over_its_twin(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    pytest.importorskip("pybullet")
    import yaml

    from iapf.cli import main

    scene_file = tmp_path / "short.yaml"
    scene_file.write_text(yaml.safe_dump(SHORT), encoding="utf-8")
    out = tmp_path / "o"
    assert main(["run", str(scene_file), "--plant", "bullet", "--animate", "--out", str(out)]) == 0
    assert "animation.gif" in capsys.readouterr().out
    with Image.open(out / "animation.gif") as gif:
        assert gif.size == (640, 480)
        assert 2 <= gif.n_frames <= AnimationSettings().max_frames
    assert (out / "trajectory.csv").is_file()


def _cyan(image: NDArray[np.uint8]) -> NDArray[np.bool_]:
    """Pixels in the laser's colour (tab:cyan, 23 190 207), nothing else of the figure's."""
    rgb = image.astype(int)
    return (rgb[..., 2] > rgb[..., 0] + 80) & (rgb[..., 1] > rgb[..., 0] + 80)


def test_a_lidar_run_draws_its_scan_and_a_truth_run_does_not(scene: Scenario) -> None:
    lidar = scene.model_copy(update={"sensing": "lidar"})
    seen = simulate(lidar, "iapf", KinematicPlant())
    truth = simulate(scene, "iapf", KinematicPlant())
    assert seen.scans is not None
    assert truth.scans is None
    t = float(seen.trajectory.t[len(seen.trajectory.t) // 3])
    drawing = _Scene(lidar, [seen], None, SMALL)
    image = drawing.draw(t)
    k = seen.scans.index_at(t)
    assert k is not None
    x, y = (float(v) for v in seen.scans.points[k][0])
    row, col = _pixel(drawing.map, image.shape[0], x, y)
    assert _cyan(image[row - 2 : row + 3, col - 2 : col + 3]).any(), "no return drawn there"
    assert seen.scans.views[k].size > 0  # and a perceived obstacle drawn as well
    plain = _Scene(scene, [truth], None, SMALL).draw(t)
    assert not _cyan(plain).any()
