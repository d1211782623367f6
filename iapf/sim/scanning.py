"""A plant's optional capability: a 2-D laser scan of the world as it is now.

A plant that can scan keeps :class:`ScanningPlant`: after ``reset`` it knows the
scenario's laser (``scenario.lidar``) and the robot's mount (``RobotSpec.lidar_*``),
and :meth:`ScanningPlant.scan` returns what the laser reports at the plant's current
state (:class:`iapf.world.lidar.Scan`). The caller decides when to scan (at the
sensor's rate, not every control step). Every registered plant keeps it: the
kinematic plant by analytic ray-circle intersection, Bullet by ``rayTestBatch``,
MuJoCo by ``mj_multiRay``.
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

from iapf.core.errors import FieldValueError
from iapf.sim.plant import Plant
from iapf.world.lidar import Scan


@runtime_checkable
class ScanningPlant(Plant, Protocol):
    """A plant that carries the scenario's laser."""

    def scan(self) -> Scan:
        """The laser's scan at the current state (range noise included)."""
        ...


def scanning(plant: Plant) -> ScanningPlant:
    """``plant`` as a scanning plant.

    Raises
    ------
    FieldValueError
        The plant has no laser (naming the ``sensing`` field that asked for one).
    """
    if not isinstance(plant, ScanningPlant):
        raise FieldValueError("sensing", f"plant {plant.name!r} has no laser to scan with")
    return plant
