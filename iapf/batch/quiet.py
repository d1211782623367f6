"""Imports whose C libraries print a banner, made in a worker with its stderr silenced."""

from __future__ import annotations

import contextlib
import importlib
import os

from iapf.sim.registry import own_plant_modules


def quiet_imports() -> tuple[str, ...]:
    """Modules whose C libraries may print a banner to stderr when first imported
    (PyBullet's "pybullet build time: ..."): the package's physics plants, as their
    entry points name them (:func:`iapf.sim.registry.own_plant_modules`). A worker
    imports them before its first task with stderr closed, so no banner lands in the
    progress bar; absent ones are skipped."""
    return own_plant_modules()


def import_quietly(modules: tuple[str, ...]) -> None:
    """Import ``modules`` with file descriptor 2 pointed at the null device, then restore it."""
    saved = os.dup(2)
    try:
        with open(os.devnull, "wb") as null:
            os.dup2(null.fileno(), 2)
            for module in modules:
                with contextlib.suppress(ImportError):
                    importlib.import_module(module)
    finally:
        os.dup2(saved, 2)
        os.close(saved)
