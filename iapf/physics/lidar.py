"""The laser in Bullet: one ``rayTestBatch`` per scan, in a client of what the laser can hit.

Why not cast in the physics client itself: Bullet tests a ray against a cylinder by an
iterative GJK convex cast, about 20 µs for each cylinder the ray crosses, and it tests
every cylinder whose bounds the whole ray crosses, not only the first one hit. Through
BARN's 209 cylinders a 1,081-beam scan cost 40-120 ms there. Against a triangle mesh
Bullet intersects each ray with the triangles analytically, through the mesh's bounding
volume tree: the same scan costs 2-3 ms (measured in docs/sensing.md).

So :class:`BulletLaser` keeps a second DIRECT client, the laser's world, built once per
run from the physics client's world:

- each static cylinder as an upright prism in one triangle mesh, its vertices on the
  circle and enough faces (per radius) that none lies more than
  :data:`FACET_TOLERANCE` inside it (a beam meeting the surface head-on reads at most
  that much longer; one grazing the edge may miss it, as grazing beams already differ
  between the engines);
- each moving cylinder as a cylinder body, put before every scan where the physics
  client has it now (few, so Bullet's cylinder test costs little);
- no ground and no robot: the beams are level above the ground, and the mount is
  checked to lie above the robot's own chassis and wheels (``RobotSpec``).

Each ray is cast no farther than it need be: Bullet's walk of the mesh's bounding
volume tree visits every node along a ray's whole length, hits or not, so a short ray
costs less than a long one.

- A ray ends where it leaves the box that holds every static cylinder (when nothing
  moves), not at the laser's full range: nothing lies beyond that box to hit.
- From the second scan on, each beam is first cast only as far as the beam pointing
  the same way in the previous scan reached, plus how far the sensor has moved since,
  plus :data:`RECAST_MARGIN`. A beam that hits within that length has found its first
  hit (whatever lies nearer is within it too); a beam that does not is cast again to
  its full length. So the first cut decides only the cost, never what is found: the
  same surfaces as one full-length cast, each distance its fraction of the ray cast
  times that ray's length.
"""

from __future__ import annotations

import math

import numpy as np
import pybullet as p
from numpy.typing import NDArray

from iapf.physics.world import World
from iapf.world.lidar import LidarModel, Scan
from iapf.world.scenario import Obstacle, Scenario

#: Farthest a prism's face lies inside its cylinder's circle [m] (0.1 mm, against the
#: laser's 20 mm noise).
FACET_TOLERANCE = 1e-4
#: Added to a beam's expected range before its first, shortened cast [m] (module
#: docstring): about the length a BARN cylinder's side spans across a beam; a smaller
#: margin casts more beams twice, a larger one casts the first ones longer.
RECAST_MARGIN = 0.1


class BulletLaser:
    """The laser's world for one run (module docstring) and its scans.

    Parameters
    ----------
    world
        The physics client's world (its moving bodies are followed).
    scenario
        The run's scenario: the obstacles and their height.
    lidar
        The robot's laser.
    """

    def __init__(self, world: World, scenario: Scenario, lidar: LidarModel) -> None:
        self.lidar = lidar
        self._physics = world.client
        self.client = int(p.connect(p.DIRECT))
        height = scenario.physics.obstacle_height
        moving = {k for _, k in world.moving}
        still = [o for k, o in enumerate(scenario.obstacles) if k not in moving]
        if still:
            vertices, indices = prisms(still, height)
            shape = p.createCollisionShape(
                p.GEOM_MESH,
                vertices=vertices.tolist(),
                indices=indices.ravel().tolist(),
                flags=p.GEOM_FORCE_CONCAVE_TRIMESH,
                physicsClientId=self.client,
            )
            p.createMultiBody(0.0, shape, physicsClientId=self.client)
        # The box that holds all the laser can hit [m] (x low, y low, x high, y high),
        # padded by a centimetre; None while a moving cylinder can be anywhere.
        self._bounds: NDArray[np.float64] | None = None
        if still and not world.moving:
            centres = np.array([o.centre for o in still], dtype=float)
            radii = np.array([o.radius for o in still], dtype=float)[:, None] + 0.01
            self._bounds = np.concatenate([(centres - radii).min(0), (centres + radii).max(0)])
        self._follow: list[tuple[int, int]] = []
        # The previous scan's sensor pose and first-hit distances [m] (inf: a miss).
        self._previous: tuple[tuple[float, float, float], NDArray[np.float64]] | None = None
        for body, k in world.moving:
            o = scenario.obstacles[k]
            shape = p.createCollisionShape(
                p.GEOM_CYLINDER, radius=o.radius, height=height, physicsClientId=self.client
            )
            mirror = int(p.createMultiBody(0.0, shape, physicsClientId=self.client))
            self._follow.append((body, mirror))

    def scan(self, pose: tuple[float, float, float], stamp: float) -> Scan:
        """What the laser reports with the robot's base at ``pose`` (x [m], y [m], θ [rad]).

        The beams leave the focal point ``lidar.height`` above the ground, level; the
        first surface each one meets ends it (module docstring: each beam cast no farther
        than it need be).
        """
        for body, mirror in self._follow:
            where, turn = p.getBasePositionAndOrientation(body, physicsClientId=self._physics)
            p.resetBasePositionAndOrientation(mirror, where, turn, physicsClientId=self.client)
        lidar = self.lidar
        origin = lidar.origin(*pose)
        reach = lidar.params.range_max
        dirs = lidar.directions(origin[2])
        start = np.array([origin[0], origin[1], lidar.height])
        length = ray_lengths(start[:2], dirs, reach, self._bounds)
        first = np.minimum(length, self._expected(origin))
        found = self._cast(start, dirs, first)
        again = np.flatnonzero(np.isinf(found) & (first < length))
        if len(again):
            found[again] = self._cast(start, dirs[again], length[again])
        self._previous = (origin, found)
        return lidar.finish(found, stamp, origin)

    def _cast(
        self, start: NDArray[np.float64], dirs: NDArray[np.float64], length: NDArray[np.float64]
    ) -> NDArray[np.float64]:
        """First-hit distance [m] (inf: none) of each ray from ``start`` (x, y, z) [m]
        along ``dirs`` (N, 2), cast ``length`` (N,) [m] in one ``rayTestBatch``."""
        ends = np.empty((dirs.shape[0], 3))
        ends[:, :2] = start[:2] + length[:, None] * dirs
        ends[:, 2] = start[2]
        # Arrays, not lists: PyBullet reads an array's rows faster than a list's.
        starts = np.broadcast_to(start, ends.shape)
        results = p.rayTestBatch(starts, ends, physicsClientId=self.client)
        return _distances(results, length)

    def _expected(self, origin: tuple[float, float, float]) -> NDArray[np.float64]:
        """How far each beam is first cast from the sensor at ``origin`` [m]: what the
        previous scan's beam pointing the same way reached, plus the sensor's move and
        :data:`RECAST_MARGIN` (inf where that beam missed, looked elsewhere, or there
        was no previous scan)."""
        angles = self.lidar.angles
        out = np.full(len(angles), np.inf)
        if self._previous is None:
            return out
        (px, py, pyaw), before = self._previous
        turn = (origin[2] - pyaw + math.pi) % (2.0 * math.pi) - math.pi
        j = np.rint((angles + turn - angles[0]) / self.lidar.params.resolution).astype(np.intp)
        same = (j >= 0) & (j < len(angles))
        moved = math.hypot(origin[0] - px, origin[1] - py)
        out[same] = before[j[same]] + moved + RECAST_MARGIN
        return out

    def close(self) -> None:
        """Disconnect the laser's client."""
        if self.client >= 0:
            p.disconnect(physicsClientId=self.client)
        self.client = -1


def facets(radius: float, tolerance: float = FACET_TOLERANCE) -> int:
    """Faces of the prism standing for a cylinder of ``radius`` [m]: the fewest (at least
    16) for which the prism's faces lie within ``tolerance`` [m] inside the circle."""
    if tolerance >= radius:
        return 16
    return max(16, math.ceil(math.pi / math.acos(1.0 - tolerance / radius)))


def prisms(
    obstacles: list[Obstacle], height: float
) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    """Vertices (V, 3) [m] and triangles (T, 3) of the upright prisms, from the ground to
    ``height`` [m], standing for the cylinders (their side faces only: the beams are level)."""
    verts: list[NDArray[np.float64]] = []
    tris: list[NDArray[np.int64]] = []
    base = 0
    for o in obstacles:
        n = facets(o.radius)
        a = 2.0 * math.pi * np.arange(n) / n
        ring = np.stack(
            [o.centre[0] + o.radius * np.cos(a), o.centre[1] + o.radius * np.sin(a)], -1
        )
        v = np.empty((2 * n, 3))
        v[0::2, :2] = ring
        v[1::2, :2] = ring
        v[0::2, 2] = 0.0
        v[1::2, 2] = height
        k = np.arange(n)
        lo, hi = base + 2 * k, base + 2 * ((k + 1) % n)
        tris.append(np.stack([lo, hi, lo + 1], -1))
        tris.append(np.stack([hi, hi + 1, lo + 1], -1))
        verts.append(v)
        base += 2 * n
    return np.concatenate(verts), np.concatenate(tris).astype(np.int64)


def ray_lengths(
    start: NDArray[np.float64],
    dirs: NDArray[np.float64],
    reach: float,
    bounds: NDArray[np.float64] | None,
) -> NDArray[np.float64]:
    """How far each ray from ``start`` (x, y) [m] along ``dirs`` (N, 2) need be cast [m]:
    to where it leaves ``bounds`` (x low, y low, x high, y high) [m], at most ``reach``,
    and at least 1 mm (a ray that never meets the box is cast that far, and misses)."""
    if bounds is None:
        return np.full(dirs.shape[0], reach)
    with np.errstate(divide="ignore", invalid="ignore"):
        far = np.where(dirs > 0.0, bounds[2:], bounds[:2])  # the side each ray heads for
        out = np.where(dirs != 0.0, (far - start) / dirs, np.inf)
    lengths: NDArray[np.float64] = np.clip(out.min(axis=1), 1e-3, reach)
    return lengths


def _distances(
    results: list[tuple[object, ...]], length: float | NDArray[np.float64]
) -> NDArray[np.float64]:
    """First-hit distance of each ray [m] (``inf`` for a miss) from ``rayTestBatch``'s
    rows, for rays cast ``length`` [m] (one for all, or one each)."""
    hit = np.fromiter((row[0] != -1 for row in results), dtype=bool, count=len(results))
    fraction = np.fromiter((row[2] for row in results), dtype=float, count=len(results))
    return np.where(hit, fraction * length, np.inf)
