"""What one scan and its perception cost, per plant (docs/sensing.md's speed table).

Usage: ``python scripts/scan_speed.py [SCENES] [--scans N]``, scenes as in
``sensing_compare.py`` (default ``BARN-0,en3``). For each scene and plant: the robot
at its start, ``N`` scans after ``reset``; the fastest and the median scan [ms]. On
Bullet also the same beams cast in the physics client itself (the cast before the
laser had a world of its own), in the same process: its median over the laser's.
Then the perception of the kinematic plant's scans: the tracker's update and the
occupancy grid's, median [ms].
"""

from __future__ import annotations

import argparse
import statistics
import time
from collections.abc import Callable

import numpy as np
import pybullet as p
from sensing_compare import _scene  # type: ignore[import-not-found]

from iapf.physics.bullet_plant import BulletPlant
from iapf.physics.lidar import _distances
from iapf.sim.laser_sight import MapParams, ScanMap
from iapf.sim.perception import PerceptionParams, Tracker
from iapf.sim.registry import make_plant
from iapf.sim.scanning import scanning
from iapf.world.lidar import LidarModel, Scan


def _times(call: Callable[[], object], count: int) -> list[float]:
    out = []
    for _ in range(count):
        started = time.perf_counter()
        call()
        out.append(1e3 * (time.perf_counter() - started))
    return out


def _in_physics_client(plant: BulletPlant, lidar: LidarModel) -> Scan:
    """The beams cast among the physics client's own cylinders."""
    s = plant.state
    origin = lidar.origin(s.x, s.y, s.theta)
    reach = lidar.params.range_max
    start = np.array([origin[0], origin[1], lidar.height])
    ends = np.empty((lidar.angles.shape[0], 3))
    ends[:, :2] = start[:2] + reach * lidar.directions(origin[2])
    ends[:, 2] = lidar.height
    starts = np.broadcast_to(start, ends.shape).tolist()
    rows = p.rayTestBatch(starts, ends.tolist(), physicsClientId=plant.world.client)
    return lidar.finish(_distances(rows, reach), s.t, origin)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("scenes", nargs="?", default="BARN-0,en3")
    parser.add_argument("--scans", type=int, default=20)
    args = parser.parse_args()
    for name in args.scenes.split(","):
        scene = _scene(name).model_copy(update={"sensing": "lidar"})
        for plant_name in ("kinematic", "bullet", "mujoco"):
            plant = make_plant(plant_name)
            plant.reset(scene)
            laser = scanning(plant)
            t = _times(laser.scan, args.scans)
            line = f"{name} {plant_name}: scan {min(t):.2f}-{statistics.median(t):.2f} ms"
            if isinstance(plant, BulletPlant):
                lidar = LidarModel(scene.lidar, scene.robot)
                old = _times(lambda: _in_physics_client(plant, lidar), args.scans)  # noqa: B023
                ratio = statistics.median(old) / statistics.median(t)
                line += f"; in the physics client {statistics.median(old):.1f} ms ({ratio:.0f}x)"
            print(line, flush=True)
            if plant_name == "kinematic":
                scan = laser.scan()
                tracker = Tracker(scene.lidar, PerceptionParams())
                grid = ScanMap(MapParams())
                tt = _times(lambda: tracker.update(scan), args.scans)  # noqa: B023
                tg = _times(lambda: grid.add(scan), args.scans)  # noqa: B023
                print(
                    f"{name} perception: tracker {statistics.median(tt):.2f} ms, "
                    f"grid {statistics.median(tg):.2f} ms",
                    flush=True,
                )
            plant.close()


if __name__ == "__main__":
    main()
