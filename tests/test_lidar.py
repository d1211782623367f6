"""The 2-D LiDAR: the device's figures, the analytic ray cast, the three plants agreeing."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from iapf.core.errors import InputFileError
from iapf.core.raycast import first_hits
from iapf.sim.registry import make_plant
from iapf.world.barn import barn_scenario
from iapf.world.lidar import LidarParams, Scan, compare_scans
from iapf.world.robot import load_robot_spec
from iapf.world.scenario import Scenario, load_scenario, scenario_from_mapping

ROOT = Path(__file__).resolve().parents[1]
BARN = ROOT / "tests" / "data" / "barn"
PLANTS = ("kinematic", "bullet", "mujoco")


def _scan(plant_name: str, scenario: Scenario) -> Scan:
    plant = make_plant(plant_name)
    try:
        plant.reset(scenario)
        return plant.scan()  # type: ignore[attr-defined,no-any-return]
    finally:
        plant.close()


def test_the_default_laser_is_the_ust10lx() -> None:
    p = LidarParams()
    assert p.beams == 1081
    assert math.degrees(p.angles[-1] - p.angles[0]) == pytest.approx(270.0)
    assert p.period == pytest.approx(0.025)
    assert load_robot_spec("jackal").lidar_z == pytest.approx(0.3049)


def test_a_laser_inside_the_robot_is_refused(tmp_path: Path) -> None:
    spec = tmp_path / "low.yaml"
    spec.write_text("name: low\nlidar_z: 0.05\n")
    with pytest.raises(InputFileError, match="lidar_z"):
        load_robot_spec(str(spec))


def test_a_ray_hits_the_near_side_of_a_circle() -> None:
    angles = np.array([0.0, math.pi / 2, math.pi])
    hits = first_hits(
        (0.0, 0.0), angles, np.array([[3.0, 0.0], [0.0, 9.0]]), np.array([1.0, 0.5]), 8.0
    )
    assert hits[0] == pytest.approx(2.0)
    assert math.isinf(hits[1])  # its near side, 8.5 m away, is beyond the 8 m reach
    assert math.isinf(hits[2])


@settings(max_examples=60, deadline=None)
@given(
    cx=st.floats(-5, 5),
    cy=st.floats(-5, 5),
    r=st.floats(0.05, 1.0),
    yaw=st.floats(-math.pi, math.pi),
)
def test_every_hit_lies_on_a_circle_and_nothing_is_nearer(
    cx: float, cy: float, r: float, yaw: float
) -> None:
    if math.hypot(cx, cy) <= r + 1e-6:
        return
    angles = LidarParams().angles + yaw
    hits = first_hits((0.0, 0.0), angles, np.array([[cx, cy]]), np.array([r]), 20.0)
    seen = np.isfinite(hits)
    pts = np.stack([hits[seen] * np.cos(angles[seen]), hits[seen] * np.sin(angles[seen])], -1)
    assert np.allclose(np.hypot(pts[:, 0] - cx, pts[:, 1] - cy), r, atol=1e-9)
    # A dense brute-force march finds no circle point nearer along any beam.
    s = np.linspace(0.0, 20.0, 4001)
    for a, h in zip(angles[::40], hits[::40], strict=True):
        inside = np.hypot(s * math.cos(a) - cx, s * math.sin(a) - cy) < r - 1e-3
        first = s[inside][0] if inside.any() else math.inf
        assert h <= first + 1e-9


def _scenes() -> list[Scenario]:
    return [load_scenario(ROOT / "scenarios" / "en3.yaml"), barn_scenario(BARN, 0, "jackal")]


@pytest.mark.parametrize("scene", [0, 1], ids=["EN3", "BARN-0"])
def test_the_three_plants_agree_within_the_noise(scene: int) -> None:
    scenario = _scenes()[scene]
    scans = {name: _scan(name, scenario) for name in PLANTS}
    noise = scenario.lidar.noise
    for other in ("bullet", "mujoco"):
        agreement = compare_scans(scans["kinematic"], scans[other], noise)
        assert agreement.agrees(0.99), (other, agreement)
    assert np.isfinite(scans["kinematic"].ranges).sum() > 50


@pytest.mark.parametrize("plant_name", ["bullet", "mujoco", "kinematic"])
def test_a_shifted_mount_disagrees(plant_name: str) -> None:
    scenario = barn_scenario(BARN, 0, "jackal")
    moved = scenario.model_copy(
        update={"robot": scenario.robot.__class__(**{**_fields(scenario), "lidar_x": 0.155})}
    )
    reference = _scan("kinematic", scenario)
    agreement = compare_scans(reference, _scan(plant_name, moved), scenario.lidar.noise)
    assert not agreement.agrees(0.99), agreement
    assert agreement.worst > 0.05


def _fields(scenario: Scenario) -> dict[str, object]:
    from dataclasses import asdict

    return asdict(scenario.robot)


def test_noise_is_seeded_and_of_the_stated_size() -> None:
    base = load_scenario(ROOT / "scenarios" / "en3.yaml")
    data = base.model_dump(mode="json")
    quiet = scenario_from_mapping({**data, "lidar": {"noise": 0.0}}, "quiet")
    truth = _scan("kinematic", quiet)
    first, again = _scan("kinematic", base), _scan("kinematic", base)
    assert np.array_equal(first.ranges, again.ranges, equal_nan=True)
    hit = np.isfinite(truth.ranges) & np.isfinite(first.ranges)
    err = first.ranges[hit] - truth.ranges[hit]
    assert 0.5 * base.lidar.noise < float(np.std(err)) < 1.5 * base.lidar.noise
