"""Physics validation in PyBullet: the only package that imports ``pybullet``.

The pure parts (the wheel-speed mapper, URDF rendering, timing, quaternion arithmetic)
import no simulator and are safe anywhere. :class:`BulletPlant` and the benchmark
are loaded on first access (module ``__getattr__``), so ``import iapf.physics`` or
``import iapf.physics.urdf`` does not import pybullet.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

from iapf.drive.timing import PhysicsLoopBench, PhysicsRateError
from iapf.physics.urdf import render_urdf, write_urdf
from iapf.sim.wheels import WheelMapper, WheelSpeeds

if TYPE_CHECKING:
    from iapf.physics.bullet_plant import BulletPlant, PlantDiagnostics
    from iapf.physics.throughput import measure_physics_loop, physics_loop_vs_raw_step

_LAZY = {
    "BulletPlant": "iapf.physics.bullet_plant",
    "PlantDiagnostics": "iapf.physics.bullet_plant",
    "measure_physics_loop": "iapf.physics.throughput",
    "physics_loop_vs_raw_step": "iapf.physics.throughput",
}

__all__ = [
    "BulletPlant",
    "PhysicsLoopBench",
    "PhysicsRateError",
    "PlantDiagnostics",
    "WheelMapper",
    "WheelSpeeds",
    "measure_physics_loop",
    "physics_loop_vs_raw_step",
    "render_urdf",
    "write_urdf",
]


def __getattr__(name: str) -> Any:
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'iapf.physics' has no attribute {name!r}")
    return getattr(importlib.import_module(module), name)
