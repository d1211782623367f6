"""The robot's body layout beyond its spec: what every engine's model is built from.

The URDF (:mod:`iapf.physics.urdf`) and the MJCF (:mod:`iapf.physics_mujoco.mjcf`)
both place the chassis and the casters from these, so the two engines simulate the
same body. Why two casters and a centre of mass behind the axle: see
:mod:`iapf.physics.urdf`.
"""

from __future__ import annotations

from iapf.world.robot import CASTER_SETBACK, RobotSpec

#: The chassis's centre of mass lies this far behind the axle [m]; about
#: COM_BEHIND_AXLE / caster setback of the chassis weight rests on the rear caster.
COM_BEHIND_AXLE = 0.02
#: Height of the front caster's bottom above flat ground [m]: it touches only when
#: the robot pitches forward by about FRONT_CASTER_GAP / caster setback rad.
FRONT_CASTER_GAP = 0.003
#: Caster mass [kg]; small so it barely moves the centre of mass.
CASTER_MASS = 0.05


def body_centre_height(spec: RobotSpec) -> float:
    """Height of the chassis cylinder's centre above the axle [m]."""
    return spec.ground_clearance + 0.5 * spec.body_height - spec.wheel_radius


def caster_offset(spec: RobotSpec) -> tuple[float, float, float]:
    """Rear caster's centre in the base link frame [m] (the front one mirrors it in x).

    Its bottom touches the ground when the robot stands on flat ground.
    """
    return (-CASTER_SETBACK * spec.footprint_radius, 0.0, spec.caster_radius - spec.wheel_radius)


def chassis_inertia(spec: RobotSpec) -> tuple[float, float, float]:
    """Principal moments of a skid base's chassis about its centre [kg m^2]: a solid
    box of the footprint (or a cylinder of the footprint radius), ``body_height`` tall."""
    mb, hb = spec.body_mass, spec.body_height
    if spec.footprint.is_box:
        length, width = spec.footprint_length, spec.footprint_width
        return (
            mb * (width**2 + hb**2) / 12,
            mb * (length**2 + hb**2) / 12,
            mb * (length**2 + width**2) / 12,
        )
    rb = spec.footprint_radius
    side = mb * (3 * rb**2 + hb**2) / 12
    return (side, side, mb * rb**2 / 2)
