"""Rolling resistance from the robot spec, the same in every physics engine (pure math).

A tyre or a ball rolling on a floor deforms at its contact, so the normal force ``N``
acts a small distance ``c`` ahead of the contact point (the spec's rolling-friction
lever arms, ``wheel_rolling_friction`` and ``caster_rolling_friction`` [m]). The
result is a torque ``N c`` against the rolling, that is a force ``N c / r`` against
the motion at a wheel or ball of radius ``r``.

The engines' own rolling-friction models differ (Bullet applies a contact torque,
MuJoCo a soft rolling constraint of condim 6; measured on the default robot before
this module: 0.065 and 0.040 m/s^2 of coast-down deceleration from one spec), so
both plants switch theirs off and apply these instead:

- on each driven wheel, a torque ``N_w c_w`` against its joint speed, added to the
  motor's torque (the reaction acts on the chassis, as the tyre's offset normal
  force's does through the axle);
- at each ball caster's contact point, a force ``N_c c_c / r_c`` against the
  point's horizontal velocity. The casters are frictionless contacts in both engines
  (``PhysicsParams.caster_friction`` 0): a free ball rolls in any direction at once,
  so it constrains nothing and only resists; this force is that resistance. The
  ball's own spin inertia is left out (0.05 kg, r_c 0.025 m: 1e-5 kg m^2).

The loads ``N`` are the static ones of the robot standing on flat ground
(:func:`static_loads`), from the body layout both engines build
(:mod:`iapf.world.body`). Near zero speed each term is a steep linear ramp (full at
:data:`CREEP_SPEED` at the contact) instead of a sign, so a robot at rest is not
shaken by a flipping force.
"""

from __future__ import annotations

import math
from typing import Final, Protocol

from pydantic.dataclasses import dataclass

from iapf.core.control import Command
from iapf.core.params import STRICT, param
from iapf.sim.plant import State
from iapf.world.body import CASTER_MASS, COM_BEHIND_AXLE, caster_offset
from iapf.world.robot import RobotSpec
from iapf.world.scenario import Scenario

#: Contact speed [m/s] at which the rolling resistance reaches its full value; below
#: it the resistance grows linearly from zero (a regularised Coulomb law).
CREEP_SPEED: Final = 1.0e-3


@dataclass(frozen=True, config=STRICT)
class StaticLoads:
    """Normal forces on the robot's contacts standing on flat ground."""

    wheel: float = param(0.0, "N", "Normal force on each driven wheel", ge=0)
    caster: float = param(0.0, "N", "Normal force on the rear caster (the front one hovers)", ge=0)
    wheels: int = param(2, "1", "Number of driven wheels", ge=1)


def total_mass(spec: RobotSpec) -> float:
    """Mass of the robot as both engines build it: chassis, wheels and casters [kg]."""
    casters = 2 * CASTER_MASS if spec.drive == "differential" else 0.0
    return spec.body_mass + len(spec.wheel_offsets) * spec.wheel_mass + casters


def static_loads(spec: RobotSpec, gravity: float) -> StaticLoads:
    """The robot's weight split over its contacts at rest on flat ground [N].

    A differential base stands on its two wheels and its rear caster (the front caster
    hovers, :data:`iapf.world.body.FRONT_CASTER_GAP`): moments about the axle give
    the caster's share of the chassis (centre of mass :data:`COM_BEHIND_AXLE` behind
    the axle) and of the casters' own weight. A skid base's centre of mass is at its
    centre, so its four wheels share the weight equally.
    """
    weight = total_mass(spec) * gravity
    count = len(spec.wheel_offsets)
    if spec.drive != "differential":
        return StaticLoads(wheel=weight / count, caster=0.0, wheels=count)
    setback = -caster_offset(spec)[0]  # rear caster's distance behind the axle
    # Moments of the weights about the axle: the chassis's acts behind it, the two
    # casters' (at +-setback, equal masses) cancel.
    behind = spec.body_mass * gravity * COM_BEHIND_AXLE
    caster = behind / setback
    return StaticLoads(wheel=(weight - caster) / count, caster=caster, wheels=count)


def rolling_resistance_force(spec: RobotSpec, gravity: float) -> float:
    """Total force [N] the spec's rolling resistance puts against straight motion."""
    loads = static_loads(spec, gravity)
    wheels = loads.wheels * loads.wheel * spec.wheel_rolling_friction / spec.wheel_radius
    return wheels + loads.caster * spec.caster_rolling_friction / spec.caster_radius


def equivalent_mass(spec: RobotSpec) -> float:
    """Mass [kg] a force along the robot's path accelerates when it rolls straight.

    The robot's mass and the spin of everything geared to its wheels, each as an
    equivalent mass ``J / r^2``: every wheel's inertia about its axle ``m_w r^2 / 2``,
    and each of the two motors' rotor as its wheel sees it
    (:attr:`RobotSpec.reflected_inertia`: the gearbox stays engaged, so an unpowered
    rotor is back-driven).
    """
    r = spec.wheel_radius
    spin = len(spec.wheel_offsets) * 0.5 * spec.wheel_mass * r**2 + 2 * spec.reflected_inertia
    return total_mass(spec) + spin / r**2


def coast_down_deceleration(spec: RobotSpec, gravity: float) -> float:
    """Deceleration [m/s^2] of the robot rolling straight with its motors unpowered:
    the rolling-resistance force (:func:`rolling_resistance_force`) over the
    :func:`equivalent_mass`."""
    return rolling_resistance_force(spec, gravity) / equivalent_mass(spec)


def launch_acceleration(spec: RobotSpec, gravity: float, torque: float) -> float:
    """Acceleration [m/s^2] of the robot rolling straight, each motor holding ``torque``
    [N·m] at its wheel, against the rolling resistance (no slip)."""
    drive = 2 * torque / spec.wheel_radius
    return (drive - rolling_resistance_force(spec, gravity)) / equivalent_mass(spec)


class RollingResistance:
    """The resisting wheel torques and caster force of one robot, each driver tick.

    Parameters
    ----------
    spec
        Lever arms [m], radii [m] and the body layout.
    gravity
        [m/s^2], for the static loads.
    """

    __slots__ = ("caster_force", "caster_height", "per_side", "wheel_creep")

    def __init__(self, spec: RobotSpec, gravity: float) -> None:
        loads = static_loads(spec, gravity)
        # One motor per side: a skid base's rear wheel is geared to the front one, so
        # the side's joint carries both wheels' resistance.
        sides = loads.wheels // 2
        self.per_side = sides * loads.wheel * spec.wheel_rolling_friction
        self.wheel_creep = CREEP_SPEED / spec.wheel_radius
        self.caster_force = loads.caster * spec.caster_rolling_friction / spec.caster_radius
        #: Depth of the caster's contact point below its centre [m].
        self.caster_height = spec.caster_radius

    def wheel_torques(self, motor: list[float], speed: tuple[float, float]) -> list[float]:
        """The motor torques [N·m] plus each side's rolling resistance at ``speed`` [rad/s]."""
        per_side, creep = self.per_side, self.wheel_creep
        # sign(speed), linear within the creep speed of zero; written out, as this runs
        # at the driver rate.
        left, right = speed[0] / creep, speed[1] / creep
        left = -1.0 if left < -1.0 else (1.0 if left > 1.0 else left)
        right = -1.0 if right < -1.0 else (1.0 if right > 1.0 else right)
        return [motor[0] - per_side * left, motor[1] - per_side * right]

    def caster(self, vx: float, vy: float) -> tuple[float, float]:
        """Force [N] on the rear caster's contact moving at (vx, vy) [m/s], any frame."""
        if self.caster_force == 0.0:
            return (0.0, 0.0)
        speed = math.hypot(vx, vy)
        if speed == 0.0:
            return (0.0, 0.0)
        scale = -self.caster_force * min(1.0, speed / CREEP_SPEED) / speed
        return (scale * vx, scale * vy)


class HeldTorque:
    """Motors holding one torque, in place of :class:`iapf.drive.motor.WheelDrives`: every
    tick asks ``torque`` [N·m] of both wheels whatever their references (0: switched
    off, a coast-down)."""

    __slots__ = ("held", "torque")

    saturated_fraction = 0.0

    def __init__(self, torque: float = 0.0) -> None:
        self.held = float(torque)
        self.torque = [self.held, self.held]

    def update(self, reference: tuple[float, float], speed: tuple[float, float]) -> list[float]:
        """The held torque [N·m] for both wheels."""
        del reference, speed
        return [self.held, self.held]


def fit_deceleration(times: list[float], speeds: list[float]) -> float:
    """Least-squares deceleration [m/s^2] of a coast-down: minus the slope of speed
    [m/s] over time [s] (needs two samples or more)."""
    count = len(times)
    if count < 2 or count != len(speeds):
        raise ValueError("a coast-down fit needs two or more (time, speed) samples")
    mean_t, mean_v = sum(times) / count, sum(speeds) / count
    spread = sum((t - mean_t) ** 2 for t in times)
    slope = sum((t - mean_t) * (v - mean_v) for t, v in zip(times, speeds, strict=True)) / spread
    return -slope


class CoastingPlant(Protocol):
    """A physics plant that can roll the robot with its motors held (both engines)."""

    def reset(self, scenario: Scenario) -> State: ...

    def step(self, command: Command, dt: float) -> State: ...

    def coast_down(
        self, speed: float, dt: float, steps: int, torque: float = 0.0
    ) -> list[float]: ...


def _roll(
    plant: CoastingPlant, scenario: Scenario, speed: float, seconds: float, torque: float
) -> float:
    """Settle the robot 0.5 s, roll it from ``speed`` [m/s] with both motors holding
    ``torque`` [N·m] for ``seconds``, and fit its deceleration [m/s^2], skipping the
    first 0.1 s."""
    dt = scenario.simulation.dt
    plant.reset(scenario)
    for _ in range(round(0.5 / dt)):
        plant.step(Command(0.0, 0.0), dt)
    steps = max(20, round(seconds / dt))
    speeds = plant.coast_down(speed, dt, steps, torque)
    skip = round(0.1 / dt)
    times = [dt * (k + 1) for k in range(steps)]
    return fit_deceleration(times[skip:], speeds[skip:])


def measure_coast_down(plant: CoastingPlant, scenario: Scenario) -> float:
    """Coast-down deceleration [m/s^2] in ``plant``: launched at half ``v_max`` with the
    motors off, fitted over the time the spec's figure takes to shed 60 % of that
    speed (so the robot is still rolling), at most 1.5 s."""
    spec = scenario.robot
    speed = 0.5 * spec.v_max
    expected = coast_down_deceleration(spec, scenario.physics.gravity)
    seconds = min(1.5, 0.6 * speed / expected) if expected > 0.0 else 1.5
    return _roll(plant, scenario, speed, seconds, 0.0)


def measure_launch(plant: CoastingPlant, scenario: Scenario, torque: float) -> float:
    """Acceleration [m/s^2] from rest in ``plant`` with both motors holding ``torque``
    [N·m], fitted over 0.1-0.5 s."""
    return -_roll(plant, scenario, 0.0, 0.5, torque)
