"""Headless camera frames of a PyBullet world (TinyRenderer, DIRECT mode, no display).

The camera follows the robot from behind and above at a fixed distance, so the
robot (40 cm across) stays large enough to see its wheels and heading, and the
obstacles near it come into view as it passes them. It looks up to the horizon, so
the goal ahead is in view from across the arena.

:func:`dress_world` gives a world built for the camera what the camera must show and
physics does without: a plain floor (the renderer's default is a checkerboard), the
robot in colour (chassis blue, wheels dark; the URDF's default grey is lost against
the floor) and the goal as a green post on a disc of the goal tolerance. The goal's
shapes are visual only (no collision shape), so they change no contact, clearance
or trajectory. Which plant drew the frame is said by the figure around it
(:mod:`iapf.report.animation` titles the panel with the plant's name).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pybullet as p
from numpy.typing import NDArray

from iapf.physics.world import World

#: Floor colour (RGBA): a plain light grey, against which red obstacles and the blue
#: robot stand out.
FLOOR_RGBA = (0.82, 0.82, 0.80, 1.0)
#: Chassis colour (RGBA).
ROBOT_RGBA = (0.15, 0.35, 0.85, 1.0)
#: Wheel colour (RGBA).
WHEEL_RGBA = (0.15, 0.15, 0.15, 1.0)
#: Goal marker colour (RGBA).
GOAL_RGBA = (0.1, 0.75, 0.2, 1.0)
#: Goal post radius and height [m]: tall enough to see over the obstacles from afar.
_POST_RADIUS_M = 0.08
_POST_HEIGHT_M = 1.0
#: Goal disc thickness [m] (its radius is the goal tolerance).
_DISC_M = 0.01

#: Camera pitch below the horizon [deg]: a little less than half the field of view,
#: so the horizon runs just below the top of the image and the goal ahead is in view
#: from across the arena.
_PITCH_DEG = -26.0
#: Vertical field of view [deg].
_FOV_DEG = 60.0
#: Camera distance from the robot [m]: about 4 m of floor fill the view.
_DISTANCE_M = 3.0


@dataclass(frozen=True, slots=True)
class CameraView:
    """A camera's image size and projection (the view follows the robot).

    Attributes
    ----------
    width, height
        Image size [px].
    projection
        Column-major 4x4 projection matrix as PyBullet returns it (16 floats).
    """

    width: int
    height: int
    projection: tuple[float, ...]


def chase_view(client: int, width: int = 320, height: int = 240) -> CameraView:
    """A camera of ``width`` x ``height`` px, each in [16, 1024], for PyBullet ``client``."""
    if not (16 <= width <= 1024 and 16 <= height <= 1024):
        raise ValueError(f"camera image {width}x{height} px is outside 16..1024 px")
    projection = p.computeProjectionMatrixFOV(
        fov=_FOV_DEG, aspect=width / height, nearVal=0.05, farVal=50.0, physicsClientId=client
    )
    return CameraView(width, height, tuple(projection))


def dress_world(world: World, goal: Sequence[float], tolerance: float) -> None:
    """Colour ``world`` for the camera and mark the goal (see the module docstring).

    Parameters
    ----------
    goal
        The goal (x, y) [m].
    tolerance
        The goal tolerance [m], the radius of the disc drawn around it.
    """
    client = world.client
    p.changeVisualShape(
        world.ground, -1, rgbaColor=FLOOR_RGBA, textureUniqueId=-1, physicsClientId=client
    )
    for link in range(-1, p.getNumJoints(world.robot, physicsClientId=client)):
        colour = ROBOT_RGBA if link == world.body_link else WHEEL_RGBA
        p.changeVisualShape(world.robot, link, rgbaColor=colour, physicsClientId=client)
    x, y = float(goal[0]), float(goal[1])
    for radius, height in ((_POST_RADIUS_M, _POST_HEIGHT_M), (max(tolerance, 0.05), _DISC_M)):
        shape = p.createVisualShape(
            p.GEOM_CYLINDER,
            radius=radius,
            length=height,
            rgbaColor=GOAL_RGBA,
            physicsClientId=client,
        )
        p.createMultiBody(
            baseMass=0.0,
            baseCollisionShapeIndex=-1,
            baseVisualShapeIndex=shape,
            basePosition=(x, y, 0.5 * height),
            physicsClientId=client,
        )


def render_frame(world: World, camera: CameraView) -> NDArray[np.uint8]:
    """One RGB image of ``world`` seen from behind the robot, with the CPU TinyRenderer.

    Returns
    -------
    NDArray[np.uint8]
        Shape (height, width, 3).
    """
    position, orientation = p.getBasePositionAndOrientation(
        world.robot, physicsClientId=world.client
    )
    yaw = p.getEulerFromQuaternion(orientation, physicsClientId=world.client)[2]
    view = p.computeViewMatrixFromYawPitchRoll(
        cameraTargetPosition=(position[0], position[1], 0.0),
        distance=_DISTANCE_M,
        # PyBullet's camera yaw 0 looks along +y; -90 deg puts it behind a robot facing +x.
        yaw=float(np.degrees(yaw)) - 90.0,
        pitch=_PITCH_DEG,
        roll=0.0,
        upAxisIndex=2,
        physicsClientId=world.client,
    )
    _, _, rgba, _, _ = p.getCameraImage(
        camera.width,
        camera.height,
        viewMatrix=view,
        projectionMatrix=camera.projection,
        renderer=p.ER_TINY_RENDERER,
        flags=p.ER_NO_SEGMENTATION_MASK,
        physicsClientId=world.client,
    )
    image = np.asarray(rgba, dtype=np.uint8).reshape(camera.height, camera.width, 4)
    return np.ascontiguousarray(image[:, :, :3])
