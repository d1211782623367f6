"""The Jackal's spec: a four-wheel skid-steer base with a box footprint, validated."""

from __future__ import annotations

import dataclasses
import itertools
import math
from typing import Any

import pytest
import yaml
from pydantic import TypeAdapter

from iapf.core.control import Command
from iapf.core.errors import InputFileError
from iapf.sim.plant import State
from iapf.sim.registry import make_plant
from iapf.sim.wheels import WheelMapper, skid_slip
from iapf.world.assets import sim_assets_dir
from iapf.world.robot import RobotSpec, load_robot_file, load_robot_spec
from iapf.world.scenario import Scenario, scenario_from_mapping
from iapf.world.yamlio import load_yaml_mapping

JACKAL = load_robot_spec("jackal")


def test_the_jackal_is_a_skid_steer_box_with_its_published_figures() -> None:
    assert JACKAL.drive == "skid"
    assert (JACKAL.footprint_length, JACKAL.footprint_width) == (0.508, 0.430)
    assert JACKAL.v_max == 2.0
    assert [name for name, _, _ in JACKAL.wheel_offsets] == [
        "left",
        "right",
        "rear_left",
        "rear_right",
    ]
    box = JACKAL.footprint
    assert box.is_box
    assert box.inscribed == pytest.approx(0.215)
    # The bounding circle bounds the box, and no more than rounding allows.
    assert 0.0 <= JACKAL.footprint_radius - (0.254**2 + 0.215**2) ** 0.5 < 1e-4


def test_the_two_wheel_robots_keep_a_circle() -> None:
    for name in ("diffbot", "turtlebot3_burger"):
        spec = load_robot_spec(name)
        assert spec.drive == "differential"
        assert not spec.footprint.is_box
        assert len(spec.wheel_offsets) == 2


def _jackal_with(tmp_path: Any, **changes: Any) -> RobotSpec:
    data = dict(load_yaml_mapping(sim_assets_dir() / "jackal.yaml"))
    data.update(changes)
    path = tmp_path / "robot.yaml"
    path.write_text(yaml.safe_dump(data), encoding="utf-8")
    return load_robot_file(path)


@pytest.mark.parametrize(
    ("changes", "field"),
    [
        ({"wheelbase": 0.0}, "wheelbase"),  # skid needs two axles
        ({"drive": "differential"}, "wheelbase"),  # one axle has no wheelbase
        ({"footprint_width": 0.0}, "footprint_width"),  # half a box
        ({"footprint_radius": 0.30}, "footprint_radius"),  # circle inside the box corners
        ({"footprint_length": 0.40}, "footprint_length"),  # wheels stick out ahead
        ({"footprint_width": 0.40}, "footprint_width"),  # wheels stick out sideways
        ({"drive": "tracked"}, "drive"),
        ({"track_multiplier": 0.9}, "track_multiplier"),  # a track narrower than the wheels
    ],
)
def test_inconsistent_layouts_are_refused_naming_the_field(
    tmp_path: Any, changes: dict[str, Any], field: str
) -> None:
    with pytest.raises(InputFileError) as err:
        _jackal_with(tmp_path, **changes)
    assert err.value.field == field


def test_the_unchanged_file_is_accepted(tmp_path: Any) -> None:
    assert _jackal_with(tmp_path) == JACKAL


def test_replace_validates_too() -> None:
    with pytest.raises(ValueError, match="wheelbase"):
        dataclasses.replace(JACKAL, wheelbase=0.0)


def _scene(obstacles: list[dict[str, Any]], theta: float = 0.0) -> Scenario:
    return scenario_from_mapping(
        {
            "name": "jackal",
            "robot": "jackal",
            "start": {"x": 0.0, "y": 0.0, "theta": theta},
            "goal": {"x": 6.0, "y": 0.0},
            "obstacles": obstacles,
            "simulation": {"time_limit": 30.0},
        }
    )


def _drive(plant_name: str, scenario: Scenario, command: Command, seconds: float) -> State:
    plant = make_plant(plant_name)
    try:
        state = plant.reset(scenario)
        dt = scenario.simulation.dt
        for _ in range(round(seconds / dt)):
            state = plant.step(command, dt)
            if state.contact or state.fault:
                break
        return state
    finally:
        plant.close()


PHYSICS = [
    pytest.param("bullet", marks=pytest.mark.physics),
    pytest.param("mujoco", marks=pytest.mark.mujoco),
]


@pytest.mark.parametrize("plant_name", PHYSICS)
def test_the_four_wheels_drive_it_straight_and_the_turns_scrub(plant_name: str) -> None:
    state = _drive(plant_name, _scene([]), Command(1.0, 0.0), 2.0)
    assert state.fault is None
    assert state.x == pytest.approx(1.75, abs=0.05)  # 0.5 s ramp at 2 m/s^2, then 1 m/s
    assert abs(state.y) < 0.01
    # Turning in place, the wheels scrub sideways: the base turns, but by less than the
    # unicycle's 1.8 rad (2 rad/s for 1 s, after the 0.2 s ramp at alpha_max).
    spin = _drive(plant_name, _scene([]), Command(0.0, 2.0), 1.0)
    assert spin.fault is None
    assert 0.05 < spin.theta < 1.7


@pytest.mark.parametrize("plant_name", PHYSICS)
def test_the_physics_chassis_is_the_box(plant_name: str) -> None:
    """An obstacle 3 cm off the long side: no contact standing, where the bounding circle
    would touch; driving sideways is impossible, but a spin brings the corner round."""
    beside = _scene([{"centre": [0.0, 0.32], "radius": 0.075}])
    assert not _drive(plant_name, beside, Command(0.0, 0.0), 0.5).contact
    assert _drive(plant_name, beside, Command(0.0, 2.0), 3.0).contact
    ahead = _scene([{"centre": [0.60, 0.0], "radius": 0.075}])
    hit = _drive(plant_name, ahead, Command(0.5, 0.0), 3.0)
    assert hit.contact
    # The nose (x = 0.254 m ahead of the centre) meets the obstacle's face at 0.525 m.
    assert hit.x == pytest.approx(0.60 - 0.075 - 0.254, abs=0.03)


def test_skid_slip_leaves_the_scrub_out_and_sees_spinning_wheels() -> None:
    # Turning in place: the sides' rims run at ±u, the base does not move along.
    assert skid_slip(0.098, -5.0, 5.0, 0.0) == 0.0
    # Both sides spinning at 10 rad/s, the base stuck: all of it is slip.
    assert skid_slip(0.098, 10.0, 10.0, 0.0) == pytest.approx(0.98)
    assert skid_slip(0.098, 10.0, 10.0, 0.98) == pytest.approx(0.0)


@pytest.mark.parametrize("plant_name", PHYSICS)
def test_a_full_rate_turn_is_no_slip_fault(plant_name: str) -> None:
    """At the spec's omega_max the wheels scrub hard, which is no loss of traction."""
    state = _drive(plant_name, _scene([]), Command(0.0, JACKAL.omega_max), 3.0)
    assert state.fault is None


def test_the_skid_mapper_commands_the_effective_track_and_reads_it_back() -> None:
    mapper = WheelMapper(JACKAL)
    spin = mapper.to_wheels(0.0, 1.0)
    # jackal_control's wheel_separation_multiplier: 1.5 x the geometric track.
    assert spin.right == pytest.approx(1.0 * 1.5 * JACKAL.track / 2 / JACKAL.wheel_radius)
    assert spin.left == pytest.approx(-spin.right)
    assert mapper.to_body(spin.left, spin.right) == pytest.approx((0.0, 1.0))
    plain = WheelMapper(dataclasses.replace(JACKAL, track_multiplier=1.0)).to_wheels(0.0, 1.0)
    assert spin.right == pytest.approx(1.5 * plain.right)


def test_a_two_wheel_spec_is_stored_without_the_multiplier() -> None:
    """Scenario hashes (file names) of the two-wheel robots stay as they were."""
    spec = load_robot_spec("diffbot")
    assert spec.track_multiplier == 1.0
    dump = TypeAdapter(RobotSpec).dump_python
    assert "track_multiplier" not in dump(spec)
    assert dump(JACKAL)["track_multiplier"] == 1.5


def _spin_rate(plant_name: str, spec: RobotSpec) -> float:
    """Turn rate [rad/s] over the last second of a 3 s spin commanded at 2 rad/s."""
    scene = _scene([]).model_copy(update={"robot": spec})
    plant = make_plant(plant_name)
    try:
        state = plant.reset(scene)
        heading = []
        for _ in range(300):
            state = plant.step(Command(0.0, 2.0), 0.01)
            heading.append(state.theta)
    finally:
        plant.close()
    turned = sum(math.remainder(b - a, math.tau) for a, b in itertools.pairwise(heading[199:]))
    return turned / 1.0


@pytest.mark.parametrize("plant_name", PHYSICS)
def test_the_effective_track_brings_the_physics_spin_closer_to_the_command(
    plant_name: str,
) -> None:
    geometric = _spin_rate(plant_name, dataclasses.replace(JACKAL, track_multiplier=1.0))
    effective = _spin_rate(plant_name, JACKAL)
    assert 0.0 < geometric < effective < 2.0
    assert effective > 1.1 * geometric


@pytest.mark.parametrize("plant_name", ["kinematic", *PHYSICS])
def test_a_cylinder_beside_the_tyre_but_off_the_box_is_no_contact(plant_name: str) -> None:
    """2 cm off the box's long side, level with the front wheel: no plant may report a
    contact (MuJoCo's wheel sphere, 0.078 m wider than the tyre, once did). The same
    cylinder 2 cm ahead of the box, on the wheel's line, is hit driving at it."""
    x, y = JACKAL.wheelbase / 2, JACKAL.track / 2
    beside = [{"centre": [x, 0.5 * JACKAL.footprint_width + 0.075 + 0.02], "radius": 0.075}]
    assert not _drive(plant_name, _scene(beside), Command(0.0, 0.0), 0.5).contact
    ahead = [{"centre": [0.5 * JACKAL.footprint_length + 0.075 + 0.02, y], "radius": 0.075}]
    assert _drive(plant_name, _scene(ahead), Command(0.3, 0.0), 1.5).contact


@pytest.mark.parametrize("plant_name", ["kinematic", *PHYSICS])
@pytest.mark.parametrize(("off", "touches"), [(0.003, False), (-0.005, True)])
def test_driving_past_a_cylinder_only_the_box_touches(
    plant_name: str, off: float, touches: bool
) -> None:
    """Driving straight past a cylinder whose surface is ``off`` beyond the box's long
    side: 3 mm off, no plant reports a contact, though the front and rear wheels' collision
    spheres sweep 0.07 m into it (Bullet's default filter rule once let them meet it);
    5 mm inside the side, the box's front corner meets it."""
    y = 0.5 * JACKAL.footprint_width + 0.075 + off
    state = _drive(
        plant_name, _scene([{"centre": [1.0, y], "radius": 0.075}]), Command(0.5, 0.0), 3.0
    )
    assert state.contact is touches
    if touches:  # the front corner reaches the cylinder's near side, x = 1.0 - ~0.06 m
        assert 0.6 < state.x < 0.8
    else:
        assert state.x > 1.3  # driven right past it
