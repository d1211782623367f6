"""Shared look of the figures: planner colours, resolution, an Agg figure, saving a PNG."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from types import MappingProxyType
from typing import Any

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from iapf.core.outfile import open_binary_output
from iapf.core.text import visible
from iapf.sim.registry import RegistryError, declaration

#: Default resolution of saved figures [dots per inch].
DPI = 120

#: Colours of the planners that declare no style (:class:`iapf.core.declare.Style`).
_EXTRA_COLOURS = ("tab:purple", "tab:orange", "tab:brown", "tab:pink", "tab:olive", "tab:cyan")

OBSTACLE_COLOUR = "0.35"

#: Colour and legend label per plant, so every figure names the plant that made a path;
#: another plant (a plug-in) gets :func:`plant_style`'s fallback.
PLANT_STYLE: Mapping[str, tuple[str, str]] = MappingProxyType(
    {
        "kinematic": ("tab:blue", "ideal (kinematic)"),
        "bullet": ("tab:orange", "physics (PyBullet)"),
        "mujoco": ("tab:green", "physics (MuJoCo)"),
    }
)


def plant_style(plant: str) -> tuple[str, str]:
    """Colour and legend label of ``plant`` (:data:`PLANT_STYLE`, else purple and its name)."""
    return PLANT_STYLE.get(plant, ("tab:purple", f"physics ({plain(plant)})"))


def plain(text: str) -> str:
    """``text`` shown as written (controls made visible, :func:`iapf.core.text.visible`):
    a ``$`` would start matplotlib's mathtext (and a name
    such as ``a $\\bad{$ b`` would fail to draw), so each is escaped."""
    return visible(text).replace("$", r"\$")


def planner_style(planner: str, index: int) -> tuple[str, str]:
    """Colour and label for ``planner``: its declared style, else a colour of the cycle
    picked by ``index`` and its name (also for a name that no longer loads)."""
    try:
        style = declaration(planner).style
    except RegistryError:
        style = None
    if style is not None:
        return style.colour, style.label
    return _EXTRA_COLOURS[index % len(_EXTRA_COLOURS)], planner


def new_figure(width: float, height: float) -> Figure:
    """A Figure with its own Agg canvas (no pyplot), constrained layout."""
    fig = Figure(figsize=(width, height), layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def save_png(fig: Figure, path: Path | str, dpi: int) -> Path:
    """Save ``fig`` as a PNG at ``path`` (parents created); returns the path."""
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    with open_binary_output(out) as handle:
        fig.savefig(handle, dpi=dpi, format="png")
    return out


def save_figure(fig: Any, path: Path, dpi: int) -> Path:
    """Save a figure as a PNG at ``path`` without the Software tag (stable bytes), through
    :func:`iapf.core.outfile.open_output`; returns the path."""
    with open_binary_output(path) as handle:
        fig.savefig(handle, dpi=dpi, format="png", metadata={"Software": None})
    return path
