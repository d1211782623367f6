"""Locate the bundled ``sim_assets/`` and ``scenarios/`` folders (and the BARN sample).

In a source checkout (or an editable install) they sit beside the package; in a
wheel they are packaged under ``iapf/_data/``.
"""

from __future__ import annotations

from pathlib import Path

_PACKAGE = Path(__file__).resolve().parents[1]  # the iapf/ folder


def _find(name: str) -> Path:
    for candidate in (_PACKAGE.parent / name, _PACKAGE / "_data" / name):
        if candidate.is_dir():
            return candidate
    raise FileNotFoundError(f"bundled folder {name!r} not found beside or inside the package")


def sim_assets_dir() -> Path:
    """The folder holding the robot spec and URDF."""
    return _find("sim_assets")


def scenarios_dir() -> Path:
    """The folder holding the bundled scenario files (EN1-EN6)."""
    return _find("scenarios")


def barn_sample_dir() -> Path:
    """The folder of the three BARN worlds the project carries (0, 2 and 250, with their
    path files and MIT licence): ``sim_assets/barn``."""
    return sim_assets_dir() / "barn"
