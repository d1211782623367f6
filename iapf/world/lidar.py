"""The 2-D LiDAR: the device's published figures, the beams it casts and the scan it returns.

The defaults are the Hokuyo UST-10LX, the laser of the BARN Challenge's Jackal
(``JACKAL_LASER_MODEL ust10`` in the challenge's run.py):

- [UST] Hokuyo Automatic, UST-10LX/20LX instruction manual (Clearpath Robotics docs,
  clearpath_robotics_016359-TDS2): a 905 nm laser scanning a horizontal plane over
  270 degrees in 0.25 degree steps (1,081 beams); measuring range 0.06-10 m; scan
  time 25 ms (40 Hz); accuracy +-40 mm.
- [IAPF] The accuracy read as two standard deviations of a Gaussian range error
  (sigma = 20 mm): the datasheet gives a bound, not a distribution.

Where the laser sits is the robot's business (``RobotSpec.lidar_x``, ``lidar_y``,
``lidar_z``: its focal point in the base frame, height above the ground). Each plant
finds the true first-hit distance of every beam its own way (analytic circles on the
kinematic plant, ``rayTestBatch`` in Bullet, ``mj_multiRay`` in MuJoCo); this module
turns those distances into what the device reports (:meth:`LidarModel.finish`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import NDArray
from pydantic.dataclasses import dataclass as pydantic_dataclass

from iapf.core.params import STRICT, param
from iapf.world.robot import RobotSpec


@pydantic_dataclass(frozen=True, config=STRICT)
class LidarParams:
    """A planar scanning laser (defaults: Hokuyo UST-10LX, sources in the module docstring)."""

    fov: float = param(
        math.radians(270.0),
        "rad",
        "Field of view, centred on the heading [UST]",
        gt=0,
        le=2 * math.pi,
    )
    resolution: float = param(
        math.radians(0.25), "rad", "Angle between adjacent beams [UST]", gt=1e-4, le=0.5
    )
    range_min: float = param(0.06, "m", "Nearest return reported [UST]", ge=0, le=1.0)
    range_max: float = param(10.0, "m", "Farthest return reported [UST]", gt=0, le=100.0)
    rate: float = param(40.0, "Hz", "Scans per second [UST] 25 ms scan time", gt=0, le=1000.0)
    noise: float = param(
        0.02, "m", "Std of the Gaussian range error [IAPF] from [UST]'s +-40 mm", ge=0, le=0.5
    )
    seed: int = param(0, "1", "Seed of the range noise (runs are repeatable)", ge=0)

    @property
    def beams(self) -> int:
        """Number of beams in one scan (1,081 for the UST-10LX)."""
        return math.floor(self.fov / self.resolution + 1e-9) + 1

    @property
    def angles(self) -> NDArray[np.float64]:
        """Beam angles in the sensor frame [rad], shape (beams,), counter-clockwise."""
        half = 0.5 * (self.beams - 1) * self.resolution
        return np.linspace(-half, half, self.beams)

    @property
    def period(self) -> float:
        """Time between scans [s]."""
        return 1.0 / self.rate


@dataclass(frozen=True, eq=False)  # arrays: identity equality
class Scan:
    """One scan as the device reports it.

    Attributes
    ----------
    angles
        Beam angles in the sensor frame [rad], shape (N,).
    ranges
        Measured range of each beam [m], shape (N,); ``inf`` where nothing returned
        within ``range_max`` (or nearer than ``range_min``).
    stamp
        Simulation time of the scan [s].
    origin
        The sensor's pose in the world when it scanned: x [m], y [m], yaw [rad].

    A scan is not changed once made: what is derived from it (:attr:`returns`,
    :meth:`points`) is computed on first use and kept, read-only.
    """

    angles: NDArray[np.float64]
    ranges: NDArray[np.float64]
    stamp: float
    origin: tuple[float, float, float]

    @cached_property
    def returns(self) -> NDArray[np.intp]:
        """Indices of the beams that returned (finite range), increasing, shape (M,)."""
        beams = np.flatnonzero(np.isfinite(self.ranges))
        beams.flags.writeable = False
        return beams

    @cached_property
    def _points(self) -> NDArray[np.float64]:
        beams = self.returns
        x, y, yaw = self.origin
        a = self.angles[beams] + yaw
        r = self.ranges[beams]
        pts = np.empty((len(beams), 2))
        pts[:, 0] = x + r * np.cos(a)
        pts[:, 1] = y + r * np.sin(a)
        pts.flags.writeable = False
        return pts

    def points(self) -> NDArray[np.float64]:
        """World positions of the finite returns [m], shape (M, 2), in beam order
        (read-only: the same array on every call)."""
        return self._points


class LidarModel:
    """One robot's laser for one run: where its beams start and go, and its noise.

    Parameters
    ----------
    params
        The device.
    spec
        The robot, for the mount (``lidar_x``, ``lidar_y``, ``lidar_z``).
    """

    def __init__(self, params: LidarParams, spec: RobotSpec) -> None:
        self.params = params
        self.mount = (float(spec.lidar_x), float(spec.lidar_y))
        self.height = float(spec.lidar_z)
        self.angles = params.angles
        self._rng = np.random.default_rng(params.seed)

    def origin(self, x: float, y: float, theta: float) -> tuple[float, float, float]:
        """The sensor's world pose (x [m], y [m], yaw [rad]) with the base at ``(x, y, θ)``."""
        c, s = math.cos(theta), math.sin(theta)
        mx, my = self.mount
        return (x + c * mx - s * my, y + s * mx + c * my, theta)

    def base(self, origin: tuple[float, float, float]) -> tuple[float, float, float]:
        """The base's world pose (x [m], y [m], θ [rad]) when the sensor is at ``origin``
        (the inverse of :meth:`origin`)."""
        x, y, yaw = origin
        c, s = math.cos(yaw), math.sin(yaw)
        mx, my = self.mount
        return (x - c * mx + s * my, y - s * mx - c * my, yaw)

    def directions(self, yaw: float) -> NDArray[np.float64]:
        """Unit world directions of the beams with the sensor at ``yaw`` [rad], shape (N, 2)."""
        a = self.angles + yaw
        return np.stack([np.cos(a), np.sin(a)], axis=-1)

    def finish(
        self, true_ranges: NDArray[np.float64], stamp: float, origin: tuple[float, float, float]
    ) -> Scan:
        """The scan reported for these true first-hit distances [m] (``inf``: no hit).

        Adds the Gaussian range error (seeded), then drops returns outside
        ``[range_min, range_max]``.
        """
        p = self.params
        ranges = np.asarray(true_ranges, dtype=float).copy()
        if p.noise > 0.0:
            ranges += p.noise * self._rng.standard_normal(ranges.shape)
        ranges[(ranges < p.range_min) | (ranges > p.range_max)] = np.inf
        return Scan(self.angles, ranges, stamp, origin)


@dataclass(frozen=True)
class ScanAgreement:
    """How far two scans of the same scene, from the same pose, agree.

    Attributes
    ----------
    beams
        Number of beams compared.
    within
        Fraction of beams that agree: both miss, or both return and the ranges
        differ by at most the tolerance.
    worst
        Largest range difference over beams where both return [m].
    """

    beams: int
    within: float
    worst: float

    def agrees(self, fraction: float) -> bool:
        """Whether at least ``fraction`` of the beams agree."""
        return self.within >= fraction


def compare_scans(a: Scan, b: Scan, tolerance: float) -> ScanAgreement:
    """Beam-by-beam agreement of two scans with the same beams (``tolerance`` [m]).

    Raises
    ------
    ValueError
        The scans do not have the same beams.
    """
    if a.angles.shape != b.angles.shape or not np.allclose(a.angles, b.angles):
        raise ValueError("the scans do not have the same beams")
    fa, fb = np.isfinite(a.ranges), np.isfinite(b.ranges)
    both = fa & fb
    diff = np.abs(a.ranges[both] - b.ranges[both])
    good = int((~fa & ~fb).sum()) + int((diff <= tolerance).sum())
    worst = float(diff.max()) if diff.size else 0.0
    return ScanAgreement(len(a.ranges), good / len(a.ranges), worst)
