"""Where the robot first touches an obstacle in a Bullet run of a BARN world, and whether
its box footprint does too.

For each world: run ``route-iapf`` (or PLANNER) with the Jackal on Bullet; at the first
control step whose read-back reports a contact, print which link of the robot touched
(``-1`` the chassis, ``0``-``3`` the wheels: front left, front right, rear left, rear
right), the contact point in the robot's frame (x forward, y left of the box centre, z
above the ground), Bullet's contact distance, and the gap from the box footprint at
that pose to the nearest cylinder (:mod:`iapf.core.footprint`; negative: overlapping).
Run on the code before commit 91845ef (PyBullet's default collision-filter rule, the
obstacles in PyBullet's default group), it shows the wheel spheres' false contacts of
docs/barn.md, "Bullet's collisions"; since, the same runs report none.

Usage::

    python scripts/barn_contacts.py BARN 140 188 [--planner route-iapf]
"""

from __future__ import annotations

import math
import sys

import numpy as np
import pybullet as p

from iapf.physics.bullet_plant import BulletPlant
from iapf.physics.readback import Readback
from iapf.sim.loop import simulate
from iapf.world.barn import barn_scenario

#: (contact point, base position, base orientation) of each point of the first contact.
Seen = list[tuple[tuple[object, ...], tuple[float, ...], tuple[float, ...]]]


def keep_first_contact(seen: Seen) -> None:
    """Wrap the read-back's all-contacts query so it keeps the first contact it reports."""
    inner = Readback._touching

    def touching(readback: Readback) -> bool:
        found = inner(readback)
        if found and not seen:
            client, robot = readback.client, readback.robot
            com, q = p.getBasePositionAndOrientation(robot, physicsClientId=client)
            for point in p.getContactPoints(robot, physicsClientId=client):
                if point[2] != readback.ground and point[8] <= 0.0:
                    seen.append((point, com, q))
        return found

    Readback._touching = touching  # type: ignore[method-assign]


def main(folder: str, worlds: list[int], planner: str) -> None:
    seen: Seen = []
    keep_first_contact(seen)

    for world in worlds:
        seen.clear()
        scenario = barn_scenario(folder, world, "jackal")
        result = simulate(scenario, planner, BulletPlant())
        print(f"world {world}: {result.reason.value}, {result.message}")
        if not seen:
            continue
        point, com, q = seen[0]
        inverse = p.invertTransform(com, q)
        local = p.multiplyTransforms(inverse[0], inverse[1], point[5], (0.0, 0.0, 0.0, 1.0))[0]
        yaw = math.atan2(2 * (q[3] * q[2] + q[0] * q[1]), 1 - 2 * (q[1] ** 2 + q[2] ** 2))
        centres = np.array([o.centre for o in scenario.obstacles])
        radii = np.array([o.radius for o in scenario.obstacles])
        gap = float(np.min(scenario.robot.footprint.gaps(com[0], com[1], yaw, centres, radii)))
        print(
            f"  link {point[3]}, at x {local[0]:+.3f} y {local[1]:+.3f} z {point[5][2]:.3f} m, "
            f"distance {point[8]:.1e} m; box footprint's gap {gap:+.3f} m"
        )


if __name__ == "__main__":
    args = sys.argv[1:]
    name = "route-iapf"
    if "--planner" in args:
        at = args.index("--planner")
        name = args[at + 1]
        del args[at : at + 2]
    main(args[0], [int(a) for a in args[1:]], name)
