"""Where rays in the plane first meet circles: the analytic LiDAR's geometry (pure).

A ray from ``o`` along the unit direction ``d`` meets the circle of centre ``c`` and
radius ``r`` at the smallest ``s >= 0`` with ``|o + s d - c| = r``; with ``f = o - c``
that is ``s = -(f·d) - sqrt((f·d)^2 - |f|^2 + r^2)`` when the root is real. A ray whose
origin lies inside a circle does not see that circle (as in the physics engines' ray
tests, which report the first surface entered).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray


def first_hits(
    origin: tuple[float, float],
    angles: NDArray[np.float64],
    centres: NDArray[np.float64],
    radii: NDArray[np.float64],
    reach: float,
) -> NDArray[np.float64]:
    """Distance along each ray to the first circle it meets [m]; ``inf`` for none within ``reach``.

    Parameters
    ----------
    origin
        The rays' common origin (x, y) [m].
    angles
        World directions of the rays [rad], shape (N,), increasing and evenly spaced.
    centres, radii
        Circles, shapes (K, 2) [m] and (K,) [m].
    reach
        Longest distance looked at [m]; circles wholly beyond it are skipped.

    Vectorised over (ray, circle) pairs: each circle in reach is tested only against
    the rays inside the angle it subtends, ``bearing ± asin(r / d)``.
    """
    n = angles.shape[0]
    out = np.full(n, np.inf)
    if centres.shape[0] == 0 or n == 0:
        return out
    f = np.asarray(origin, dtype=float)[None, :] - centres
    dist2 = np.einsum("ij,ij->i", f, f)
    outside = dist2 - radii * radii
    near = (outside > 0.0) & (dist2 < (reach + radii) ** 2)
    if not near.any():
        return out
    f, outside, r = f[near], outside[near], radii[near]
    d = np.sqrt(dist2[near])
    step = (angles[-1] - angles[0]) / (n - 1) if n > 1 else 1.0
    half = np.arcsin(np.minimum(1.0, r / d))
    # The bearing of each circle, unwrapped to lie nearest the rays' middle direction.
    mid = 0.5 * (angles[0] + angles[-1])
    bearing = np.arctan2(-f[:, 1], -f[:, 0])
    bearing = mid + (bearing - mid + np.pi) % (2 * np.pi) - np.pi
    lo = np.clip(np.ceil((bearing - half - angles[0]) / step), 0, n).astype(int)
    hi = np.clip(np.floor((bearing + half - angles[0]) / step) + 1, 0, n).astype(int)
    counts = np.maximum(hi - lo, 0)
    if not counts.any():
        return out
    which = np.repeat(np.arange(len(counts)), counts)
    offsets = np.arange(counts.sum()) - np.repeat(np.cumsum(counts) - counts, counts)
    beam = lo[which] + offsets
    a = angles[beam]
    b = np.cos(a) * f[which, 0] + np.sin(a) * f[which, 1]
    disc = b * b - outside[which]
    with np.errstate(invalid="ignore"):
        s_hit = -b - np.sqrt(disc)
    s_hit = np.where((disc >= 0.0) & (s_hit >= 0.0), s_hit, np.inf)
    np.minimum.at(out, beam, s_hit)
    return np.where(out <= reach, out, np.inf)
