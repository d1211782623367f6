"""The differential-drive robot's dimensions, actuators and limits, from ``sim_assets/``.

One spec feeds every plant: the URDF and MJCF are rendered from it, the command
limiter and the wheel-speed mapper read their limits from it, and the physics plants
build their motor model from its actuator fields. The spec files cite the source of
every value.
"""

from __future__ import annotations

import difflib
import math
import re
from pathlib import Path
from types import MappingProxyType
from typing import Any, Final, Literal

from pydantic import SerializerFunctionWrapHandler, model_serializer, model_validator
from pydantic.dataclasses import dataclass

from iapf.core.control import ControllerParams
from iapf.core.errors import FieldValueError, InputFileError
from iapf.core.footprint import Footprint
from iapf.core.params import STRICT, param
from iapf.core.shield import Motion
from iapf.world.assets import sim_assets_dir
from iapf.world.scenario_validation import validate_strict
from iapf.world.yamlio import load_yaml_mapping

_ROBOT_NAME = re.compile(r"[A-Za-z0-9_][A-Za-z0-9_.-]*")

#: Casters' centre distance ahead of and behind the axle, as a fraction of the
#: footprint radius (the URDF puts them there; :class:`RobotSpec` checks they fit).
CASTER_SETBACK: Final = 0.75


#: The drive-layout fields' defaults (a two-wheel base with a circular footprint).
LAYOUT_DEFAULTS: Final = MappingProxyType(
    {
        "drive": "differential",
        "wheelbase": 0.0,
        "footprint_length": 0.0,
        "footprint_width": 0.0,
        "ground_clearance": 0.03,
        "track_multiplier": 1.0,
    }
)

#: Tallest chassis [m]: a wheeled ground robot well beyond any made; bounds the physics
#: world's geometry (PyBullet fails on a body of 1e308 m).
MAX_BODY_HEIGHT: Final = 5.0
#: Longest period of the driver's wheel-speed loop [s]: the longest control period
#: (simulation.dt <= 1 s); a motor driver runs its loop far faster.
MAX_DRIVER_PERIOD: Final = 1.0


@dataclass(frozen=True, config=STRICT)
class RobotSpec:
    """Geometry, masses, friction, wheel motors and command limits of the robot.

    The defaults are those of ``sim_assets/diffbot.yaml`` (Pololu 37D 30:1 gearmotors);
    the spec file gives the source of each. Seen from above, every part lies inside
    the footprint circle, which is what the kinematic plant collides with: each wheel
    (``wheel_radius`` ahead and behind its contact point, ``wheel_width`` wide, at
    ``track / 2`` from the centre) and each caster (``caster_radius`` around a point
    :data:`CASTER_SETBACK` of the footprint radius from the axle).

    A ``skid`` drive has four driven wheels at ``(±wheelbase / 2, ±track / 2)`` and no
    casters; the left pair and the right pair each turn at one speed, so the wheels
    scrub sideways whenever the base turns. A box footprint (``footprint_length`` by
    ``footprint_width``, centred on the base frame) is then what every plant and
    planner collides with; ``footprint_radius`` stays the circle that bounds it.
    """

    name: str = param("diffbot", "1", "Name of the spec (file stem in sim_assets/)")
    # -- geometry and masses ------------------------------------------------------------
    wheel_radius: float = param(0.05, "m", "Radius of each driven wheel", gt=0)
    wheel_width: float = param(0.03, "m", "Width of each driven wheel", gt=0)
    track: float = param(0.30, "m", "Distance between the wheels' contact points", gt=0)
    footprint_radius: float = param(0.20, "m", "Radius of the robot's bounding circle", gt=0)
    body_height: float = param(0.08, "m", "Height of the chassis", gt=0, le=MAX_BODY_HEIGHT)
    body_mass: float = param(4.0, "kg", "Mass of the chassis with its payload", gt=0)
    wheel_mass: float = param(0.3, "kg", "Mass of each driven wheel with its gearmotor", gt=0)
    caster_radius: float = param(0.025, "m", "Radius of the passive caster sphere", gt=0)
    # -- friction -----------------------------------------------------------------------
    wheel_rolling_friction: float = param(
        0.0005, "m", "Rolling resistance lever arm of a driven wheel (torque / normal force)", ge=0
    )
    caster_rolling_friction: float = param(
        0.001, "m", "Rolling resistance lever arm of the caster ball", ge=0
    )
    # -- wheel motors (values at the gearbox output shaft) -------------------------------
    stall_torque: float = param(1.37, "N*m", "Gearmotor stall torque τ_stall", gt=0)
    no_load_speed: float = param(34.6, "rad/s", "Gearmotor no-load speed ω_0", gt=0)
    gear_ratio: float = param(
        30.0, "1", "Gearbox reduction (stall torque and no-load speed are after it)", gt=0
    )
    rotor_inertia: float = param(
        3.7e-6,
        "kg*m^2",
        "Inertia of each motor's rotor at the motor shaft (the wheel sees gear_ratio^2 times it)",
        ge=0,
    )
    torque_time_constant: float = param(
        0.002, "s", "First-order lag of the motor torque (electrical L/R)", gt=0
    )
    driver_kp: float = param(
        0.31, "N*m*s/rad", "Proportional gain of the driver's wheel-speed PI loop", ge=0
    )
    driver_ki: float = param(
        3.1, "N*m/rad", "Integral gain of the driver's wheel-speed PI loop", ge=0
    )
    driver_period: float = param(
        0.001,
        "s",
        "Period of the driver's PI loop (rounded to whole physics steps)",
        gt=0,
        le=MAX_DRIVER_PERIOD,
    )
    # -- command limits -------------------------------------------------------------------
    max_wheel_speed: float = param(20.0, "rad/s", "Wheel speed limit", gt=0)
    v_max: float = param(1.0, "m/s", "Linear speed limit |v|", gt=0)
    omega_max: float = param(4.0, "rad/s", "Turn-rate limit |ω|", gt=0)
    a_max: float = param(1.0, "m/s^2", "Linear acceleration limit |dv/dt|", gt=0)
    alpha_max: float = param(4.0, "rad/s^2", "Angular acceleration limit |dω/dt|", gt=0)
    # -- drive layout and footprint shape (the defaults keep a two-wheel base) ---------------
    drive: Literal["differential", "skid"] = param(
        "differential",
        "1",
        "Drive layout: two wheels and casters, or four driven wheels in left and right pairs",
    )
    wheelbase: float = param(
        0.0, "m", "Distance between the front and rear axles (skid drive; 0 otherwise)", ge=0
    )
    footprint_length: float = param(
        0.0, "m", "Length of the box footprint along x (0: the footprint is the circle)", ge=0
    )
    footprint_width: float = param(
        0.0, "m", "Width of the box footprint along y (0: the footprint is the circle)", ge=0
    )
    ground_clearance: float = param(
        0.03, "m", "Gap between the chassis bottom and flat ground", gt=0
    )
    track_multiplier: float = param(
        1.0,
        "1",
        "Effective track over the geometric one in the wheel mapper: a skid base scrubs"
        " when it turns, so its controller commands the wheels as if they were this much"
        " farther apart (1: a drive whose wheels do not scrub)",
        ge=1.0,
        le=3.0,
    )
    # -- the 2-D LiDAR's mount (iapf.world.lidar): its focal point in the base frame ----------
    lidar_x: float = param(0.0, "m", "LiDAR focal point ahead of the base frame's origin")
    lidar_y: float = param(0.0, "m", "LiDAR focal point left of the base frame's origin")
    lidar_z: float = param(
        0.15, "m", "LiDAR focal point above the ground (above the chassis and wheels)", gt=0
    )

    @model_serializer(mode="wrap")
    def _omit_default_layout(self, handler: SerializerFunctionWrapHandler) -> dict[str, Any]:
        """Plain data without the layout fields a two-wheel base leaves at their defaults,
        so a scenario's content hash (its files' names) is what it was before the
        fields existed; loading the data back gives the same spec."""
        data: dict[str, Any] = handler(self)
        for name, default in LAYOUT_DEFAULTS.items():
            if name in data and data[name] == default:
                del data[name]
        return data

    @property
    def reflected_inertia(self) -> float:
        """A motor rotor's inertia as its wheel joint sees it, ``gear_ratio^2 ×
        rotor_inertia`` [kg m^2]; one motor per side (a skid base's rear wheel is
        geared to the front one, which carries it)."""
        return self.gear_ratio**2 * self.rotor_inertia

    @property
    def footprint(self) -> Footprint:
        """The outline every plant and planner collides with: the box, or the circle."""
        return Footprint(
            self.footprint_radius, 0.5 * self.footprint_length, 0.5 * self.footprint_width
        )

    @property
    def effective_track(self) -> float:
        """The wheel separation [m] the wheels are commanded with, ``track_multiplier x
        track``: what the wheel mapper uses, so what every speed limit of the wheels is
        judged by (a skid base turns slower than its geometric track says)."""
        return self.track * self.track_multiplier

    def motion(self, controller: ControllerParams) -> Motion:
        """The command limits a planner plans with, all from this spec (the one place
        they become a planner's): the fastest forward speed is the least of the
        controller's cap, the spec's ``v_max`` and the wheels' rim speed; the turn rate
        the least of the controller's and the spec's; the accelerations the spec's; the
        wheels' limit ``|v| + |omega| effective_track / 2 <= rim speed`` as the command
        limiter applies it; the footprint the spec's outline."""
        outline = self.footprint
        rim = self.max_wheel_speed * self.wheel_radius
        return Motion(
            footprint=outline.radius,
            half_length=outline.half_length,
            half_width=outline.half_width,
            v_max=min(controller.v_max, self.v_max, rim),
            omega_max=min(controller.omega_max, self.omega_max),
            a_max=self.a_max,
            alpha_max=self.alpha_max,
            rim_speed=rim,
            half_track=0.5 * self.effective_track,
        )

    @property
    def wheel_offsets(self) -> tuple[tuple[str, float, float], ...]:
        """Each wheel's name and centre (x, y) in the base frame [m].

        The first two, ``left`` and ``right``, carry the side motors; a skid drive's
        ``rear_left`` and ``rear_right`` are geared to the wheel ahead of them (one
        motor per side, as on the Jackal).
        """
        half_track = 0.5 * self.track
        if self.drive == "differential":
            return (("left", 0.0, half_track), ("right", 0.0, -half_track))
        half_base = 0.5 * self.wheelbase
        return (
            ("left", half_base, half_track),
            ("right", half_base, -half_track),
            ("rear_left", -half_base, half_track),
            ("rear_right", -half_base, -half_track),
        )

    @model_validator(mode="after")
    def _layout_consistent(self) -> RobotSpec:
        if self.drive == "skid" and self.wheelbase <= 0.0:
            raise FieldValueError("wheelbase", "a skid drive needs a wheelbase > 0 m")
        if self.drive == "differential" and self.wheelbase != 0.0:
            raise FieldValueError(
                "wheelbase", f"{self.wheelbase:g} m given for a differential drive (one axle: 0)"
            )
        if (self.footprint_length > 0.0) != (self.footprint_width > 0.0):
            raise FieldValueError(
                "footprint_width" if self.footprint_length > 0.0 else "footprint_length",
                "a box footprint needs both footprint_length and footprint_width > 0",
            )
        box = self.footprint
        if box.is_box:
            half_l, half_w = box.half_length, box.half_width
            half_diagonal = math.hypot(half_l, half_w)
            if half_diagonal > self.footprint_radius * (1 + 1e-9):
                raise FieldValueError(
                    "footprint_radius",
                    f"{self.footprint_radius:g} m does not bound the box footprint: its "
                    f"corners lie {half_diagonal:.4g} m from the centre",
                )
            reach_x = 0.5 * self.wheelbase + self.wheel_radius
            reach_y = 0.5 * self.track + 0.5 * self.wheel_width
            if reach_x > half_l or reach_y > half_w:
                raise FieldValueError(
                    "footprint_length" if reach_x > half_l else "footprint_width",
                    f"the box footprint {self.footprint_length:g} x {self.footprint_width:g} m "
                    f"does not contain the wheels (they reach {reach_x:.3g} m along and "
                    f"{reach_y:.3g} m across)",
                )
        return self

    @model_validator(mode="after")
    def _parts_inside_footprint(self) -> RobotSpec:
        footprint = self.footprint_radius
        corner = math.hypot(
            0.5 * self.wheelbase + self.wheel_radius, self.track / 2 + self.wheel_width / 2
        )
        if corner > footprint:
            raise FieldValueError(
                "footprint_radius",
                f"{footprint:g} m does not contain the wheels: their outer corners lie "
                f"{corner:.3g} m from the centre (track / 2 + wheel_width / 2 across, "
                "wheelbase / 2 + wheel_radius along)",
            )
        caster = CASTER_SETBACK * footprint + self.caster_radius
        if self.drive == "differential" and caster > footprint:
            raise FieldValueError(
                "caster_radius",
                f"{self.caster_radius:g} m makes the casters reach {caster:.3g} m from the "
                f"centre, outside footprint_radius = {footprint:g} m (at most "
                f"{(1 - CASTER_SETBACK) * footprint:.3g} m fits)",
            )
        return self

    @model_validator(mode="after")
    def _lidar_above_the_robot(self) -> RobotSpec:
        """The laser's mount, judged once the body it sits on is known to be sound."""
        top = max(self.ground_clearance + self.body_height, 2.0 * self.wheel_radius)
        if self.lidar_z <= top:
            raise FieldValueError(
                "lidar_z",
                f"{self.lidar_z:g} m is not above the robot's own top ({top:g} m): "
                "the laser would see its own chassis or wheels",
            )
        return self


def load_robot_spec(name_or_path: str | Path = "diffbot") -> RobotSpec:
    """Load a robot spec by bundled name (``sim_assets/<name>.yaml``) or by file path.

    Validated strictly, like a scenario's ``robot`` section.

    Raises
    ------
    InputFileError
        Unknown name, or a spec file with a missing, unknown or invalid field.
    """
    path = Path(name_or_path)
    if path.suffix in {".yaml", ".yml"}:
        return load_robot_file(path)
    if str(name_or_path) not in robot_names():
        raise InputFileError(
            sim_assets_dir(), "", f"unknown robot {name_or_path!r}; bundled: {robot_names()}"
        )
    return load_robot_file(sim_assets_dir() / f"{name_or_path}.yaml")


def robot_names() -> list[str]:
    """Names of the robot specs bundled in ``sim_assets/`` (file stems)."""
    return sorted(p.stem for p in sim_assets_dir().glob("*.yaml"))


def robot_from_reference(value: str, base_dir: Path) -> RobotSpec:
    """A robot spec by bundled name, or by a ``.yaml`` path relative to ``base_dir``."""
    if value.endswith((".yaml", ".yml")):
        path = Path(value)
        return load_robot_file(path if path.is_absolute() else base_dir / path)
    names = robot_names()
    if value not in names or not _ROBOT_NAME.fullmatch(value):
        hint = difflib.get_close_matches(value, names, n=1)
        raise FieldValueError(
            "",
            f"unknown robot {value!r}"
            + (f"; did you mean {hint[0]!r}?" if hint else "")
            + f" (bundled: {', '.join(names)}; or give a path ending in .yaml)",
        )
    return load_robot_file(sim_assets_dir() / f"{value}.yaml")


def load_robot_file(path: Path | str) -> RobotSpec:
    """Load and strictly validate one robot spec file.

    Raises
    ------
    InputFileError
        Naming the spec file and the offending field.
    """
    spec: RobotSpec = validate_strict(RobotSpec, load_yaml_mapping(path), path, {})
    return spec
