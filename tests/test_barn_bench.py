"""The BARN speed figures of ``iapf bench``: the estimate's arithmetic, and one real run."""

from __future__ import annotations

import pytest

from iapf.bench.barn import BarnSpeed, PassEstimate, measure_barn_run
from iapf.world.assets import barn_sample_dir
from iapf.world.barn import world_indices


def test_pass_estimate_by_hand() -> None:
    runs = (BarnSpeed(0, 10.0, 2.0), BarnSpeed(2, 30.0, 4.0))
    estimate = PassEstimate(runs, workers=2)
    # mean wall 3 s: 300 * 3 / 2 s = 7.5 min
    assert estimate.minutes == pytest.approx(7.5)
    # 40 s simulated in 6 s: every run to 100 s takes 15 s; 300 * 15 / 2 s = 37.5 min
    assert estimate.worst_minutes == pytest.approx(37.5)
    assert runs[0].real_time_factor == 5.0


def test_the_carried_worlds_are_found() -> None:
    assert world_indices(barn_sample_dir()) == [0, 2, 250]


@pytest.mark.slow
@pytest.mark.physics
def test_a_bullet_run_in_world_0_is_timed() -> None:
    speed = measure_barn_run("bullet", 0)
    assert speed.sim_time_s > 0
    assert speed.wall_time_s > 0


@pytest.mark.slow
@pytest.mark.physics
def test_a_bullet_run_in_world_0_under_the_laser_is_timed() -> None:
    from iapf.cli.bench import FIGURES

    assert {"barn_bullet_lidar_real_time_factor", "barn_bullet_lidar_over_truth"} <= set(FIGURES)
    from iapf.bench.barn import barn_lidar_real_time_factor

    assert barn_lidar_real_time_factor("bullet") > 0
