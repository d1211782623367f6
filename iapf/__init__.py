"""iapf: Improved Artificial Potential Field planning for a differential-drive robot.

The planner, controller, fields and metrics are pure NumPy; PyBullet is used only
by :mod:`iapf.physics`, imported on demand.
"""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("iapf")
except PackageNotFoundError:  # running from a source tree without an install
    __version__ = "0.0.0+unknown"

__all__ = ["__version__"]
