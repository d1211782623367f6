"""The differential-drive robot's URDF, rendered from its one spec (pure string work).

``sim_assets/diffbot.urdf`` is the output of :func:`render_urdf` for
``sim_assets/diffbot.yaml``; a test checks the committed file equals the rendering,
so the wheel-speed mapper, the kinematic collision radius and the simulated robot
can never disagree about a dimension.

Geometry (base link frame: origin at the midpoint of the wheel axle, x forward,
y left, z up; it sits at height ``wheel_radius`` when the robot stands on flat
ground):

- ``base_link``: the chassis, a vertical cylinder of radius ``footprint_radius``
  (so the robot's bounding circle seen from above is the chassis itself) and height
  ``body_height``, its bottom ``ground_clearance`` above the ground.
- ``left_wheel`` / ``right_wheel``: cylinders of ``wheel_radius`` and
  ``wheel_width`` on continuous joints about +y at y = ±``track``/2; a positive
  joint velocity drives the robot forward. They collide as spheres of
  ``wheel_radius`` (:data:`WHEEL_COLLISION`), in MuJoCo too.
- ``rear_caster`` / ``front_caster``: passive spheres of ``caster_radius`` on fixed
  joints behind and ahead of the axle; the rear one touches the ground. They are passive
  because their friction is set to ``PhysicsParams.caster_friction`` (0 by
  default): a ball caster's ball rolls and swivels freely in its socket, so it carries
  load but exerts no traction. What it does exert, its rolling resistance against the
  direction it moves (the spec's ``caster_rolling_friction``), the plant applies at
  the contact (:mod:`iapf.drive.rolling`), the same way in both engines: the stated
  equivalent of a ball that rolls and swivels.

Why two casters: the polar controller may reverse (Eq. 13 lets v < 0) and the
command can jump from +v_max to −v_max in one step; on one caster the robot then
pitches onto its chassis edge (measured: tilt 0.155 rad, the edge touching the
ground). The front caster is a guard: it sits :data:`FRONT_CASTER_GAP` above the
ground, so the robot stands on three points (wheels and rear caster) and the load
on the driven wheels is determined. With all four touching, the contact solver is
free to put the whole weight on the casters, and the wheels then spin without grip
(measured with a tall chassis). The centre of mass sits :data:`COM_BEHIND_AXLE`
behind the axle, so the robot leans on the rear caster at rest.
"""

from __future__ import annotations

import math
from pathlib import Path

from iapf.world.assets import sim_assets_dir
from iapf.world.body import (  # the body layout the URDF and the MJCF share
    CASTER_MASS,
    COM_BEHIND_AXLE,
    FRONT_CASTER_GAP,
    body_centre_height,
    caster_offset,
    chassis_inertia,
)
from iapf.world.robot import RobotSpec

#: Why the wheels collide as spheres, in both engines. On flat ground a sphere of the
#: wheel's radius touches where the tyre does, at one point; a cylinder touches at
#: its tread's two edges, which MuJoCo's cylinder-plane contacts make and break from
#: step to step (measured: turning in place at 1 rad/s, one wheel's contacts drop out
#: and the heading lags 0.11 rad in 3 s, against 0.003 rad in Bullet). The sphere
#: reaches past the tyre's sides, so the wheels touch the ground only (collision
#: filters in both engines): a tyre inside the chassis never meets an obstacle before
#: the chassis does, which the spec checks (``RobotSpec`` footprint validators).
WHEEL_COLLISION = "sphere"


def _f(value: float) -> str:
    """A number as URDF text: enough digits to round-trip the spec's values."""
    text = f"{value:.9g}"
    return "0" if text == "-0" else text


def _vec(*values: float) -> str:
    return " ".join(_f(v) for v in values)


def _inertial(mass: float, xyz: tuple[float, float, float], diag: tuple[float, ...]) -> str:
    ixx, iyy, izz = diag
    return (
        "    <inertial>\n"
        f'      <origin xyz="{_vec(*xyz)}" rpy="0 0 0"/>\n'
        f'      <mass value="{_f(mass)}"/>\n'
        f'      <inertia ixx="{_f(ixx)}" ixy="0" ixz="0" iyy="{_f(iyy)}" iyz="0"'
        f' izz="{_f(izz)}"/>\n'
        "    </inertial>\n"
    )


def _shape(tag: str, geometry: str, xyz: tuple[float, float, float], rpy: str) -> str:
    return (
        f"    <{tag}>\n"
        f'      <origin xyz="{_vec(*xyz)}" rpy="{rpy}"/>\n'
        f"      <geometry>{geometry}</geometry>\n"
        f"    </{tag}>\n"
    )


def _link(
    name: str,
    inertial: str,
    geometry: str,
    xyz: tuple[float, float, float],
    rpy: str,
    collision: str | None = None,
) -> str:
    """A link drawn as ``geometry``, colliding as ``collision`` (default: the same)."""
    touch = geometry if collision is None else collision
    shapes = _shape("visual", geometry, xyz, rpy) + _shape("collision", touch, xyz, rpy)
    return f'  <link name="{name}">\n{inertial}{shapes}  </link>\n'


def _joint(name: str, kind: str, child: str, xyz: tuple[float, float, float]) -> str:
    axis = '    <axis xyz="0 1 0"/>\n' if kind == "continuous" else ""
    return (
        f'  <joint name="{name}" type="{kind}">\n'
        '    <parent link="base_link"/>\n'
        f'    <child link="{child}"/>\n'
        f'    <origin xyz="{_vec(*xyz)}" rpy="0 0 0"/>\n'
        f"{axis}"
        "  </joint>\n"
    )


def render_urdf(spec: RobotSpec) -> str:
    """The robot's URDF text for ``spec`` (deterministic: same spec, same bytes).

    Parameters
    ----------
    spec
        Dimensions [m], masses [kg] (see :class:`iapf.world.robot.RobotSpec`).
    """
    if spec.drive == "skid":
        return _render_skid(spec)
    r, w, m = spec.wheel_radius, spec.wheel_width, spec.wheel_mass
    rb, hb, mb = spec.footprint_radius, spec.body_height, spec.body_mass
    zb = body_centre_height(spec)
    body_i = (mb * (3 * rb**2 + hb**2) / 12, mb * (3 * rb**2 + hb**2) / 12, mb * rb**2 / 2)
    # Wheel inertia about its axle (y) is m r^2 / 2; about x and z that of a cylinder
    # seen side-on.
    wheel_side = m * (3 * r**2 + w**2) / 12
    wheel_i = (wheel_side, m * r**2 / 2, wheel_side)
    rc = spec.caster_radius
    caster_i = (0.4 * CASTER_MASS * rc**2,) * 3
    # A URDF cylinder's axis is z; rolling it by π/2 about x lays it along y.
    lay = f"{_f(math.pi / 2)} 0 0"
    body_geom = f'<cylinder radius="{_f(rb)}" length="{_f(hb)}"/>'
    wheel_geom = f'<cylinder radius="{_f(r)}" length="{_f(w)}"/>'
    wheel_touch = f'<{WHEEL_COLLISION} radius="{_f(r)}"/>'
    caster_geom = f'<sphere radius="{_f(rc)}"/>'
    origin = (0.0, 0.0, 0.0)
    parts = [
        '<?xml version="1.0"?>\n',
        f"<!-- Generated by iapf.physics.urdf.render_urdf from sim_assets/{spec.name}.yaml;"
        " do not edit by hand. -->\n",
        f'<robot name="{spec.name}">\n',
        _link(
            "base_link",
            _inertial(mb, (-COM_BEHIND_AXLE, 0.0, zb), body_i),
            body_geom,
            (0.0, 0.0, zb),
            "0 0 0",
        ),
    ]
    for side, sign in (("left", 1.0), ("right", -1.0)):
        wheel = _inertial(m, origin, wheel_i)
        parts.append(_link(f"{side}_wheel", wheel, wheel_geom, origin, lay, wheel_touch))
        parts.append(
            _joint(
                f"{side}_wheel_joint",
                "continuous",
                f"{side}_wheel",
                (0.0, sign * spec.track / 2, 0.0),
            )
        )
    x, y, z = caster_offset(spec)
    for name, sign in (("rear", 1.0), ("front", -1.0)):
        caster = _inertial(CASTER_MASS, origin, caster_i)
        parts.append(_link(f"{name}_caster", caster, caster_geom, origin, "0 0 0"))
        lift = 0.0 if sign > 0 else FRONT_CASTER_GAP
        joint = _joint(f"{name}_caster_joint", "fixed", f"{name}_caster", (sign * x, y, z + lift))
        parts.append(joint)
    parts.append("</robot>\n")
    return "".join(parts)


def _render_skid(spec: RobotSpec) -> str:
    """A four-wheel skid-steer base: a box chassis (the footprint box, or a cylinder of
    the footprint radius) and four wheels at ``(±wheelbase / 2, ±track / 2)``.

    The chassis's centre of mass is its centre. The rear wheels' joints are coupled to
    the front ones by the plant (one motor per side); the URDF itself has no gears.
    """
    r, w, m = spec.wheel_radius, spec.wheel_width, spec.wheel_mass
    hb, mb = spec.body_height, spec.body_mass
    zb = body_centre_height(spec)
    body_i = chassis_inertia(spec)
    if spec.footprint.is_box:
        body_geom = f'<box size="{_vec(spec.footprint_length, spec.footprint_width, hb)}"/>'
    else:
        body_geom = f'<cylinder radius="{_f(spec.footprint_radius)}" length="{_f(hb)}"/>'
    wheel_side = m * (3 * r**2 + w**2) / 12
    wheel_i = (wheel_side, m * r**2 / 2, wheel_side)
    lay = f"{_f(math.pi / 2)} 0 0"
    wheel_geom = f'<cylinder radius="{_f(r)}" length="{_f(w)}"/>'
    wheel_touch = f'<{WHEEL_COLLISION} radius="{_f(r)}"/>'
    origin = (0.0, 0.0, 0.0)
    parts = [
        '<?xml version="1.0"?>\n',
        f"<!-- Generated by iapf.physics.urdf.render_urdf from sim_assets/{spec.name}.yaml;"
        " do not edit by hand. -->\n",
        f'<robot name="{spec.name}">\n',
        _link(
            "base_link", _inertial(mb, (0.0, 0.0, zb), body_i), body_geom, (0.0, 0.0, zb), "0 0 0"
        ),
    ]
    for name, x, y in spec.wheel_offsets:
        wheel = _inertial(m, origin, wheel_i)
        parts.append(_link(f"{name}_wheel", wheel, wheel_geom, origin, lay, wheel_touch))
        parts.append(_joint(f"{name}_wheel_joint", "continuous", f"{name}_wheel", (x, y, 0.0)))
    parts.append("</robot>\n")
    return "".join(parts)


def committed_urdf_path(spec: RobotSpec) -> Path:
    """Where the committed URDF of ``spec`` lives: ``sim_assets/<name>.urdf``."""
    return sim_assets_dir() / f"{spec.name}.urdf"


def write_urdf(spec: RobotSpec, path: Path | None = None) -> Path:
    """Render ``spec`` and write it (default: the committed location); return the path."""
    target = committed_urdf_path(spec) if path is None else Path(path)
    target.write_text(render_urdf(spec), encoding="utf-8")
    return target
