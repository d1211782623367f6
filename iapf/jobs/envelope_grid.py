"""The runs of the validation envelope: its axes, its settings and one run spec each.

Around the default robot and world, one setting at a time is moved along five axes
(:data:`AXES`): wheel friction, motor stall torque, payload, acceleration limit and
sensing latency; and one 2-D grid moves payload and acceleration limit together
(:data:`GRID`, an axis named ``payload_kg@a_max_mps2=A`` per acceleration limit A).
Every setting runs the chosen scenes and planners on the kinematic, the Bullet and the
MuJoCo plant (:data:`PLANTS`). The kinematic plant sees the robot's limits and senses
as the robot does, so the acceleration and the latency axes move it too: what a
physics run differs by is contact dynamics (motors, traction, contact); the other
axes exist only under physics.

The axes reach the motors and the traction: the 1 m/s² default asks about 0.12 N·m of
each wheel, so stall torques of 0.06-0.15 N·m saturate them; 40 kg of payload asks
more than the default motors give while the robot accelerates; 10 m/s² is the
traction limit μg at the default wheel friction 1. A payload is carried with the
driver retuned for it (:func:`vary`). A slope or a step is not an axis: both engines'
ground is one flat plane.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from typing import Final

from iapf.batch.spec import RunSpec
from iapf.core.errors import IapfError
from iapf.drive.rolling import equivalent_mass
from iapf.sim.registry import ALL_PLANTS
from iapf.world.scenario import Scenario, resolve_scenario

#: Axis name -> swept values around the default (the default itself is run once).
AXES: Final[dict[str, tuple[float, ...]]] = {
    "wheel_friction": (0.1, 0.3, 0.6),
    "stall_torque_nm": (0.06, 0.1, 0.15),
    "payload_kg": (5.0, 15.0, 40.0),
    "a_max_mps2": (0.5, 3.0, 10.0),
    "sensing_latency_s": (0.1, 0.3, 1.0),
    "payload_kg@a_max_mps2=3": (15.0, 40.0),
    "payload_kg@a_max_mps2=10": (15.0, 40.0),
}
#: The 2-D interaction grid: (row axis, column axis); its axes above are named
#: ``row@column=value`` and sweep the row axis at that column value.
GRID: Final = ("payload_kg", "a_max_mps2")
ENVS: Final = ("EN1", "EN2", "EN3", "EN4", "EN5", "EN6")
PLANNERS: Final = ("iapf", "tapf")
PLANTS: Final = ALL_PLANTS
#: Pairs judged, (reference plant, other plant).
PAIRS: Final = (("kinematic", "bullet"), ("kinematic", "mujoco"), ("bullet", "mujoco"))
#: The default setting's label.
DEFAULT: Final = ("default", math.nan)

#: A run of the envelope: (axis, value, env, planner, plant).
EnvelopeKey = tuple[str, float, str, str, str]


class EnvelopeError(IapfError, ValueError):
    """An unknown axis, environment or planner was asked for."""


def vary(scenario: Scenario, axis: str, value: float) -> Scenario:
    """``scenario`` with one envelope axis set to ``value`` (see :data:`AXES`).

    ``a_max_mps2`` also scales ``alpha_max`` by the same factor, so the wheels'
    acceleration limit moves as one. ``payload_kg`` adds to the chassis mass and
    retunes the driver for the load: the PI gains scale with the inertia each wheel
    drives, the robot's equivalent mass (:func:`iapf.drive.rolling.equivalent_mass`:
    its mass, the wheels' spin and the rotors reflected through the gearboxes, as
    both engines simulate them), so the speed loop keeps its bandwidth (the default
    gains were tuned on the unloaded robot). A grid axis ``row@column=v`` sets
    ``column`` to ``v``, then ``row`` to ``value``.
    """
    if "@" in axis:
        row, column = axis.split("@", 1)
        name, _, setting = column.partition("=")
        return vary(vary(scenario, name, float(setting)), row, value)
    robot, physics = scenario.robot, scenario.physics
    if axis == "default":
        return scenario
    if axis == "wheel_friction":
        physics = dataclasses.replace(physics, wheel_friction=value)
    elif axis == "sensing_latency_s":
        physics = dataclasses.replace(physics, sensing_latency=value)
    elif axis == "stall_torque_nm":
        robot = dataclasses.replace(robot, stall_torque=value)
    elif axis == "payload_kg":
        loaded = dataclasses.replace(robot, body_mass=robot.body_mass + value)
        scale = equivalent_mass(loaded) / equivalent_mass(robot)
        robot = dataclasses.replace(
            loaded, driver_kp=robot.driver_kp * scale, driver_ki=robot.driver_ki * scale
        )
    elif axis == "a_max_mps2":
        scale = value / robot.a_max
        robot = dataclasses.replace(robot, a_max=value, alpha_max=robot.alpha_max * scale)
    else:
        raise EnvelopeError(f"unknown envelope axis {axis!r}; choose from {', '.join(AXES)}")
    return scenario.model_copy(update={"robot": robot, "physics": physics})


def settings(axes: Sequence[str]) -> list[tuple[str, float]]:
    """The default and every swept value of ``axes``, as (axis, value) labels."""
    unknown = [a for a in axes if a not in AXES]
    if unknown:
        raise EnvelopeError(f"unknown envelope axis {unknown[0]!r}; choose from {', '.join(AXES)}")
    return [DEFAULT, *((a, v) for a in axes for v in AXES[a])]


def envelope_specs(
    envs: Sequence[str], planners: Sequence[str], axes: Sequence[str]
) -> dict[EnvelopeKey, RunSpec]:
    """Every run of the envelope, keyed by (axis, value, env, planner, plant)."""
    bad = [p for p in planners if p not in PLANNERS]
    if bad:
        raise EnvelopeError(f"unknown planner {bad[0]!r}; choose from {', '.join(PLANNERS)}")
    specs = {}
    for env in envs:
        base = resolve_scenario(env)
        for axis, value in settings(axes):
            scenario = vary(base, axis, value)
            label = () if axis == "default" else ((axis, value),)
            for planner in planners:
                for plant in PLANTS:
                    spec = RunSpec(scenario=scenario, planner=planner, plant=plant, overrides=label)
                    specs[(axis, value, env, planner, plant)] = spec
    return specs
