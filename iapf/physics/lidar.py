"""The laser in Bullet: one ``rayTestBatch`` per scan, in the plane of the focal point."""

from __future__ import annotations

import numpy as np
import pybullet as p
from numpy.typing import NDArray

from iapf.world.lidar import LidarModel, Scan


def bullet_scan(
    client: int, lidar: LidarModel, pose: tuple[float, float, float], stamp: float
) -> Scan:
    """What ``lidar`` reports with the robot's base at ``pose`` (x [m], y [m], θ [rad]).

    The beams leave the focal point ``lidar.height`` above the ground, level; the first
    body each one meets ends it (the hit fraction times ``range_max``).
    """
    origin = lidar.origin(*pose)
    reach = lidar.params.range_max
    dirs = lidar.directions(origin[2])
    start = np.array([origin[0], origin[1], lidar.height])
    ends = np.empty((dirs.shape[0], 3))
    ends[:, :2] = start[:2] + reach * dirs
    ends[:, 2] = lidar.height
    starts = np.broadcast_to(start, ends.shape)
    results = p.rayTestBatch(starts.tolist(), ends.tolist(), physicsClientId=client)
    return lidar.finish(_distances(results, reach), stamp, origin)


def _distances(results: list[tuple[object, ...]], reach: float) -> NDArray[np.float64]:
    """First-hit distance of each ray [m] (``inf`` for a miss) from ``rayTestBatch``'s rows."""
    hit = np.array([row[0] != -1 for row in results], dtype=bool)
    fraction = np.array([float(row[2]) for row in results])  # type: ignore[arg-type]
    return np.where(hit, fraction * reach, np.inf)
