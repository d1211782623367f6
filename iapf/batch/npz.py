"""Trajectories as deterministic compressed ``.npz`` bytes.

Encoding happens in the worker (it is the costly part of storing a run, and workers
run in parallel); the store only writes the bytes. Zip timestamps are fixed and no
member has ZIP64 headers, so the bytes are a pure function of the samples, whichever
Python 3.11 patch release writes them: a re-run that reproduces a run (on the host or in
the image) reproduces its file byte for byte.
"""

from __future__ import annotations

import io
import zipfile
from typing import Final

import numpy as np
from numpy.typing import NDArray

from iapf.sim.loop import Trajectory

#: Array names in a trajectory file.
KEYS: Final = ("t", "x", "y", "theta", "v", "omega", "obstacles")
_ZIP_EPOCH: Final = (1980, 1, 1, 0, 0, 0)
#: zlib level: 1 is about 3x faster than the default 6 and within 3% of its size here.
_LEVEL: Final = 1


def encode_trajectory(traj: Trajectory) -> bytes:
    """``traj`` as ``.npz`` bytes (keys :data:`KEYS`; units as in :class:`Trajectory`)."""
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w", compression=zipfile.ZIP_DEFLATED, compresslevel=_LEVEL) as zf:
        for key in KEYS:
            info = zipfile.ZipInfo(f"{key}.npy", date_time=_ZIP_EPOCH)
            info.compress_type = zipfile.ZIP_DEFLATED
            member = io.BytesIO()
            array = np.ascontiguousarray(getattr(traj, key), dtype=float)
            np.lib.format.write_array(member, array, allow_pickle=False)
            # Written whole, with its size known: no ZIP64 headers, whose bytes changed
            # between Python 3.11 patch releases (3.11.2 and 3.11.7 differ).
            zf.writestr(info, member.getvalue(), compresslevel=_LEVEL)
    return buffer.getvalue()


def decode_trajectory(data: bytes) -> dict[str, NDArray[np.float64]]:
    """The arrays of :func:`encode_trajectory` bytes, by key."""
    with np.load(io.BytesIO(data), allow_pickle=False) as npz:
        return {k: np.asarray(npz[k], dtype=float) for k in npz.files}
