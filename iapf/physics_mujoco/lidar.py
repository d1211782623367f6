"""The laser in MuJoCo: one ``mj_multiRay`` per scan, in the plane of the focal point."""

from __future__ import annotations

import mujoco
import numpy as np

from iapf.world.lidar import LidarModel, Scan


def mujoco_scan(
    model: mujoco.MjModel,
    data: mujoco.MjData,
    lidar: LidarModel,
    pose: tuple[float, float, float],
    stamp: float,
) -> Scan:
    """What ``lidar`` reports with the robot's base at ``pose`` (x [m], y [m], θ [rad]).

    The geoms' world poses are brought up to the current ``qpos`` first
    (``mj_kinematics``: ``mj_step`` leaves them at the start of the last step); the
    beams leave the focal point ``lidar.height`` above the ground, level, and the
    first geom each one meets within ``range_max`` ends it.
    """
    mujoco.mj_kinematics(model, data)
    origin = lidar.origin(*pose)
    dirs = lidar.directions(origin[2])
    n = dirs.shape[0]
    vec = np.zeros((n, 3))
    vec[:, :2] = dirs
    point = np.array([origin[0], origin[1], lidar.height])
    geomid = np.zeros(n, dtype=np.int32)
    dist = np.zeros(n)
    reach = lidar.params.range_max
    mujoco.mj_multiRay(
        model, data, point, vec.reshape(-1), None, True, -1, geomid, dist, None, n, reach
    )
    ranges = np.where((geomid >= 0) & (dist >= 0.0), dist, np.inf)
    return lidar.finish(ranges, stamp, origin)
