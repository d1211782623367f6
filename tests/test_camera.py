"""Headless camera frames of the bullet plant (TinyRenderer in DIRECT mode)."""

from __future__ import annotations

import numpy as np
import pytest

from iapf.core.control import Command
from iapf.world.scenario import scenario_from_mapping

pytestmark = pytest.mark.physics
bullet = pytest.importorskip("iapf.physics.bullet_plant")
camera = pytest.importorskip("iapf.physics.camera")

#: An obstacle 1.5 m straight ahead of the robot: inside the chase camera's view.
AHEAD = scenario_from_mapping(
    {
        "name": "AHEAD",
        "start": {"x": 0.0, "y": 0.0, "theta": 0.0},
        "goal": {"x": 5.0, "y": 0.0},
        "obstacles": [{"centre": [1.5, 0.0], "radius": 0.3}],
    }
)


def _red(image: np.ndarray) -> np.ndarray:
    """Mask of the obstacles' colour (red well above green and blue)."""
    r, g, b = (image[..., k].astype(int) for k in range(3))
    return (r > 120) & (r > g + 60) & (r > b + 60)


def _red_pixels(image: np.ndarray) -> int:
    return int(np.count_nonzero(_red(image)))


def _red_column(image: np.ndarray) -> float:
    """Mean column of the red pixels [px]."""
    return float(np.nonzero(_red(image))[1].mean())


def test_frame_shows_the_obstacle_ahead_and_follows_the_robot() -> None:
    plant = bullet.BulletPlant(camera=True)
    try:
        plant.reset(AHEAD)
        before = plant.render_frame(160, 120)
        assert before.shape == (120, 160, 3)
        assert before.dtype == np.uint8
        assert _red_pixels(before) > 50
        for _ in range(20):  # turn left on the spot, about a quarter turn
            plant.step(Command(0.0, 1.5), 0.05)
        after = plant.render_frame(160, 120)
    finally:
        plant.close()
    assert abs(_red_column(before) - 80) < 15, "the obstacle ahead is not in the middle"
    # Facing +y now, the obstacle on +x is on the robot's right: the camera turned along.
    assert _red_pixels(after) > 50
    assert _red_column(after) > 110


def test_without_camera_option_obstacles_have_no_visual_shape() -> None:
    plant = bullet.BulletPlant()
    try:
        plant.reset(AHEAD)
        image = plant.render_frame(160, 120)
    finally:
        plant.close()
    assert _red_pixels(image) == 0


def test_camera_size_is_bounded() -> None:
    with pytest.raises(ValueError, match="outside"):
        camera.chase_view(0, 4096, 100)


def _mask(image: np.ndarray, channel: int) -> np.ndarray:
    """Pixels where ``channel`` (0 red, 1 green, 2 blue) stands well above the other two."""
    c = image[..., channel].astype(int)
    others = [image[..., k].astype(int) for k in range(3) if k != channel]
    return (c > 100) & (c > others[0] + 50) & (c > others[1] + 50)


def _floor_share(image: np.ndarray) -> tuple[float, float]:
    """Shares of the two commonest colours among the pixels, coarsely binned."""
    binned = (image // 16).reshape(-1, 3)
    _, counts = np.unique(binned, axis=0, return_counts=True)
    counts = np.sort(counts)[::-1] / binned.shape[0]
    return float(counts[0]), float(counts[1]) if len(counts) > 1 else 0.0


def test_frame_shows_the_robot_the_goal_and_a_plain_floor() -> None:
    plant = bullet.BulletPlant(camera=True)
    try:
        plant.reset(AHEAD)
        image = plant.render_frame(320, 240)
    finally:
        plant.close()
    robot, goal = _mask(image, 2), _mask(image, 1)
    assert np.count_nonzero(robot) > 100  # the blue chassis, large in the middle
    assert abs(float(np.nonzero(robot)[1].mean()) - 160) < 20
    assert np.count_nonzero(goal) > 20  # the green goal post, 5 m ahead
    assert float(np.nonzero(goal)[0].mean()) < float(np.nonzero(robot)[0].mean())  # beyond it
    first, second = _floor_share(image)
    # one floor colour (88 % of the image; the sky above the horizon 10 %): the renderer's
    # default checkerboard shows two tones of 49 % each
    assert first > 0.7
    assert second < 0.25


#: The goal 2 m straight ahead with nothing between: in the laser's beams.
CLEAR = scenario_from_mapping(
    {
        "name": "CLEAR",
        "start": {"x": 0.0, "y": 0.0, "theta": 0.0},
        "goal": {"x": 2.0, "y": 0.0},
        "obstacles": [{"centre": [1.0, 1.0], "radius": 0.3}],
    }
)


def test_the_goal_marker_is_absent_without_the_camera_and_changes_no_trajectory() -> None:
    states, scans = [], []
    for with_camera in (False, True):
        plant = bullet.BulletPlant(camera=with_camera)
        try:
            plant.reset(CLEAR)
            if not with_camera:
                assert np.count_nonzero(_mask(plant.render_frame(160, 120), 1)) == 0
            scans.append(np.asarray(plant.scan().ranges))
            run = [plant.step(Command(0.5, 0.4), 0.05) for _ in range(60)]
        finally:
            plant.close()
        states.append([(s.x, s.y, s.theta) for s in run])
    assert states[0] == states[1]  # visual shapes only: the same contacts, the same path
    assert np.array_equal(scans[0], scans[1])  # and the laser does not see the goal post
    assert np.isfinite(scans[0]).any()  # (it does see the obstacle: the scan is not empty)
