"""iapf.batch.npz: trajectory files whose bytes depend on the samples only."""

from __future__ import annotations

import io
import zipfile

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from iapf.batch.npz import KEYS, decode_trajectory, encode_trajectory
from iapf.sim.loop import Trajectory


def trajectory(n: int, k: int, seed: int) -> Trajectory:
    rng = np.random.default_rng(seed)
    cols = {key: rng.normal(size=n) for key in ("t", "x", "y", "theta", "v", "omega")}
    return Trajectory(**cols, obstacles=rng.normal(size=(n, k, 2)))


@settings(max_examples=25, deadline=None)
@given(st.integers(1, 300), st.integers(0, 3), st.integers(0, 2**32 - 1))
def test_round_trip_is_exact(n: int, k: int, seed: int) -> None:
    traj = trajectory(n, k, seed)
    back = decode_trajectory(encode_trajectory(traj))
    assert set(back) == set(KEYS)
    for key in KEYS:
        assert np.array_equal(back[key], getattr(traj, key)), key


def test_no_member_has_zip64_headers() -> None:
    # ZIP64 local headers are written differently by Python 3.11.2 and 3.11.7 (the image's
    # Debian base and a host), so a file holding them differs byte for byte between the two.
    data = encode_trajectory(trajectory(2000, 2, seed=3))
    with zipfile.ZipFile(io.BytesIO(data)) as zf:
        infos = zf.infolist()
    assert [i.filename for i in infos] == [f"{k}.npy" for k in KEYS]
    for info in infos:
        assert info.extract_version == zipfile.DEFAULT_VERSION, info.filename
        assert info.date_time == (1980, 1, 1, 0, 0, 0)
        assert info.extra == b"", f"{info.filename}: extra field (ZIP64) {info.extra!r}"


def test_same_samples_same_bytes() -> None:
    assert encode_trajectory(trajectory(500, 1, seed=9)) == encode_trajectory(
        trajectory(500, 1, seed=9)
    )
    assert encode_trajectory(trajectory(500, 1, seed=9)) != encode_trajectory(
        trajectory(500, 1, seed=10)
    )
