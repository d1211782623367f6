"""The 2-D LiDAR: the device's figures, the analytic ray cast, the three plants agreeing."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from iapf.core.errors import InputFileError
from iapf.core.raycast import first_hits
from iapf.sim.registry import make_plant
from iapf.world.barn import barn_scenario
from iapf.world.lidar import LidarParams, Scan, compare_scans
from iapf.world.robot import load_robot_spec
from iapf.world.scenario import Scenario, load_scenario, scenario_from_mapping

ROOT = Path(__file__).resolve().parents[1]
BARN = ROOT / "sim_assets" / "barn"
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


@given(radius=st.floats(0.01, 5.0))
def test_every_prism_face_lies_within_the_tolerance_of_its_circle(radius: float) -> None:
    from iapf.physics.lidar import FACET_TOLERANCE, prisms
    from iapf.world.scenario import Obstacle

    vertices, triangles = prisms([Obstacle(centre=(1.0, -2.0), radius=radius)], 0.5)
    ring = vertices[0::2, :2] - np.array([1.0, -2.0])
    assert np.allclose(np.hypot(*ring.T), radius)  # vertices on the circle
    middle = 0.5 * (ring + np.roll(ring, -1, axis=0))  # nearest point of each face
    inside = radius - np.hypot(*middle.T)
    assert inside.max() <= FACET_TOLERANCE + 1e-12
    assert triangles.max() == len(vertices) - 1


def test_the_bullet_laser_follows_a_moving_obstacle() -> None:
    """EN5 with its obstacle crossing at 0.3 m/s: after 3 s the Bullet scan agrees with
    the analytic cast of the obstacle where Bullet has it, not where it started."""
    import pybullet as p

    from iapf.sim.plant import Command

    data = load_scenario(ROOT / "scenarios" / "en5.yaml").model_dump(mode="json")
    data["obstacles"][0]["velocity"] = [0.0, 0.3]
    data["sensing"] = "lidar"
    scenario = scenario_from_mapping(data)
    plant = make_plant("bullet")
    try:
        plant.reset(scenario)
        plant.scan()  # the laser's world is built at the first scan
        for _ in range(300):
            plant.step(Command(0.0, 0.0), scenario.simulation.dt)
        scan = plant.scan()  # type: ignore[attr-defined]
        world = plant.world  # type: ignore[attr-defined]
        centres = np.array([o.centre for o in scenario.obstacles])
        moved = centres.copy()
        for body, k in world.moving:
            moved[k] = p.getBasePositionAndOrientation(body, physicsClientId=world.client)[0][:2]
    finally:
        plant.close()
    assert np.abs(moved - centres).max() > 0.5  # the obstacles did move
    radii = np.array([o.radius for o in scenario.obstacles])
    x, y, yaw = scan.origin
    reach = scenario.lidar.range_max

    def analytic(where: np.ndarray) -> Scan:
        hits = first_hits((x, y), scan.angles + yaw, where, radii, reach)
        return Scan(scan.angles, hits, scan.stamp, scan.origin)

    noise = 3 * scenario.lidar.noise
    assert compare_scans(analytic(moved), scan, noise).agrees(0.99)
    assert not compare_scans(analytic(centres), scan, noise).agrees(0.99)


_JACKAL = load_robot_spec("jackal")


@settings(max_examples=50, deadline=None)
@given(
    st.floats(-20, 20),
    st.floats(-20, 20),
    st.floats(-math.pi, math.pi),
    st.floats(-0.3, 0.3),
    st.floats(-0.3, 0.3),
)
def test_the_base_pose_is_found_back_from_the_sensor_pose(
    x: float, y: float, theta: float, mx: float, my: float
) -> None:
    import dataclasses

    from iapf.world.lidar import LidarModel

    spec = dataclasses.replace(_JACKAL, lidar_x=mx, lidar_y=my)
    model = LidarModel(LidarParams(), spec)
    origin = model.origin(x, y, theta)
    assert model.base(origin) == pytest.approx((x, y, theta), abs=1e-9)
    if math.hypot(mx, my) > 1e-3:  # the sensor is off the base: the two differ
        assert math.hypot(origin[0] - x, origin[1] - y) == pytest.approx(math.hypot(mx, my))


@settings(max_examples=100, deadline=None)
@given(
    st.floats(-8.0, 8.0),
    st.floats(-8.0, 8.0),
    st.lists(st.floats(-math.pi, math.pi), min_size=1, max_size=20),
)
@example(-3.0, 4.0, [0.0])  # along the box's top side: it never enters
def test_a_bullet_ray_is_cut_only_where_nothing_lies_beyond(
    x: float, y: float, angles: list[float]
) -> None:
    """Past the length each ray is cast to, it never again enters the box of what the
    laser can hit; cut any shorter (at the near side) and some ray would."""
    from iapf.physics.lidar import ray_lengths

    bounds = np.array([-2.0, -1.0, 3.0, 4.0])
    dirs = np.stack([np.cos(angles), np.sin(angles)], axis=-1)
    start = np.array([x, y])
    length = ray_lengths(start, dirs, 10.0, bounds)
    assert np.all((length >= 1e-3) & (length <= 10.0))
    beyond = np.linspace(0.0, 1.0, 50)[None, :, None]
    tail = start + (length[:, None, None] + beyond * (10.0 - length[:, None, None])) * dirs[:, None]
    inside = (
        (tail[..., 0] > bounds[0] + 1e-9)
        & (tail[..., 0] < bounds[2] - 1e-9)
        & (tail[..., 1] > bounds[1] + 1e-9)
        & (tail[..., 1] < bounds[3] - 1e-9)
    )
    cut = length < 10.0  # the others reach the laser's range: nothing lies beyond
    assert not inside[cut, 1:].any()
    # Cut at the near side of the box instead, a ray that crosses it would enter it again.
    near = np.where(dirs > 0.0, bounds[:2], bounds[2:])
    with np.errstate(divide="ignore", invalid="ignore"):
        entry = np.nanmax(np.where(dirs != 0.0, (near - start) / dirs, -np.inf), axis=1)
    crosses = (entry > 1e-3) & (entry < length - 1e-6)
    # A ray parallel to a side and on it (or outside that slab) never enters the box.
    flat = dirs == 0.0
    crosses &= ~(flat & ((start <= bounds[:2]) | (start >= bounds[2:]))).any(axis=1)
    if crosses.any():
        early = start + (entry[:, None] + 1e-6) * dirs
        assert (
            (early[crosses, 0] > bounds[0])
            & (early[crosses, 0] < bounds[2])
            & (early[crosses, 1] > bounds[1])
            & (early[crosses, 1] < bounds[3])
        ).all()


def test_a_bullet_scan_cast_short_first_finds_what_a_full_cast_finds() -> None:
    """Along a walk through BARN world 0 (steps, turns, and a jump that leaves the
    previous scan's ranges far wrong), each scan of one laser, whose beams are first
    cast only as far as the previous scan suggests, finds the same first hits as a
    fresh laser casting every beam its full length; the walk makes some beams miss
    within their first cut and be cast again."""
    import dataclasses

    from iapf.physics.lidar import BulletLaser
    from iapf.world.lidar import LidarModel

    scenario = barn_scenario(BARN, 0, "jackal")
    exact = dataclasses.replace(scenario.lidar, noise=0.0)
    plant = make_plant("bullet")
    try:
        plant.reset(scenario)
        world = plant.world  # type: ignore[attr-defined]
        walker = BulletLaser(world, scenario, LidarModel(exact, scenario.robot))
        casts = 0
        cast = walker._cast

        def counted(*args: np.ndarray) -> np.ndarray:
            nonlocal casts
            casts += 1
            return cast(*args)

        walker._cast = counted  # type: ignore[method-assign,assignment]
        x0, y0, theta0 = scenario.start.x, scenario.start.y, scenario.start.theta
        poses = [(x0, y0 + 0.1 * k, theta0 + 0.15 * k) for k in range(8)]
        poses += [(x0 + 0.5, y0 + 2.0, theta0 - 1.0), (x0 - 0.4, y0 + 1.0, theta0 + 2.5)]
        for k, pose in enumerate(poses):
            walked = walker.scan(pose, 0.05 * k)
            fresh = BulletLaser(world, scenario, LidarModel(exact, scenario.robot))
            try:
                full = fresh.scan(pose, 0.05 * k)
            finally:
                fresh.close()
            assert np.array_equal(np.isinf(walked.ranges), np.isinf(full.ranges)), k
            hit = np.isfinite(full.ranges)
            assert hit.sum() > 50
            np.testing.assert_allclose(walked.ranges[hit], full.ranges[hit], rtol=0, atol=1e-9)
        walker.close()
    finally:
        plant.close()
    assert casts > len(poses)  # some scans cast beams a second time
