"""The wheel drives: a DC gearmotor per wheel under a wheel-speed PI loop (pure math).

Each driver tick of ``h`` seconds, for each wheel with reference speed ``ω_ref`` and
measured speed ``ω`` [rad/s]:

1. the driver's PI loop asks ``τ_ref = k_p (ω_ref − ω) + k_i ∫(ω_ref − ω) dt``;
2. the motor's torque-speed line bounds it: driving (τ with the sign of ω) at most
   ``τ_stall (1 − |ω| / ω_0)``, which is what the supply voltage leaves once the back
   EMF is paid; braking at most ``τ_stall`` (the driver's current limit, the stall
   current). While bounded the integral is frozen (conditional anti-windup), as motor
   drivers do;
3. the torque follows the bounded request with the first-order lag
   ``τ̇ = (τ_ref − τ) / T``, integrated exactly over the tick.

The physics plants apply the resulting torque to the wheel joints. No simulator is
imported here, so every engine shares one motor model.
"""

from __future__ import annotations

import math

from iapf.world.robot import RobotSpec


def torque_bound(torque: float, speed: float, stall: float, no_load: float) -> float:
    """``torque`` [N·m] clipped to a DC motor's envelope at ``speed`` [rad/s].

    Driving (same sign as ``speed``) the bound is ``stall (1 − |speed| / no_load)``,
    zero past the no-load speed; braking or at rest it is ``stall``.
    """
    driving = torque * speed > 0.0
    cap = stall * max(0.0, 1.0 - abs(speed) / no_load) if driving else stall
    return max(-cap, min(cap, torque))


class WheelDrives:
    """The two wheels' drivers and motors; :meth:`reset` at the start of a run.

    Parameters
    ----------
    spec
        Supplies ``stall_torque`` [N·m], ``no_load_speed`` [rad/s],
        ``torque_time_constant`` [s], ``driver_kp`` [N·m·s/rad], ``driver_ki`` [N·m/rad].
    tick
        Driver period ``h`` [s].
    """

    __slots__ = (
        "blend",
        "integral",
        "ki",
        "kp",
        "no_load",
        "saturated_ticks",
        "stall",
        "tick",
        "ticks",
        "torque",
    )

    def __init__(self, spec: RobotSpec, tick: float) -> None:
        self.stall = float(spec.stall_torque)
        self.no_load = float(spec.no_load_speed)
        self.kp = float(spec.driver_kp)
        self.ki = float(spec.driver_ki)
        self.tick = float(tick)
        # Exact step of the first-order lag over one tick.
        self.blend = 1.0 - math.exp(-self.tick / float(spec.torque_time_constant))
        self.torque = [0.0, 0.0]
        self.integral = [0.0, 0.0]
        self.ticks = 0
        self.saturated_ticks = 0

    def reset(self) -> None:
        """Motors at rest, integrators empty, counters zero."""
        self.torque = [0.0, 0.0]
        self.integral = [0.0, 0.0]
        self.ticks = 0
        self.saturated_ticks = 0

    @property
    def saturated_fraction(self) -> float:
        """Share of driver ticks in which either motor's request hit its envelope."""
        return self.saturated_ticks / self.ticks if self.ticks else 0.0

    def update(self, reference: tuple[float, float], speed: tuple[float, float]) -> list[float]:
        """Wheel torques [N·m] for the next tick from reference and measured speeds [rad/s].

        The arithmetic of :func:`torque_bound` is written out here: this runs at the
        driver rate, a thousand times per simulated second per wheel pair.
        """
        kp, ki, h, stall, no_load = self.kp, self.ki, self.tick, self.stall, self.no_load
        integral, torque, blend = self.integral, self.torque, self.blend
        saturated = False
        for k in (0, 1):
            w = speed[k]
            error = reference[k] - w
            request = kp * error + ki * (integral[k] + error * h)
            if request * w > 0.0:
                cap = stall * (1.0 - abs(w) / no_load)
                cap = cap if cap > 0.0 else 0.0
            else:
                cap = stall
            if request > cap:
                bounded, saturated = cap, True
            elif request < -cap:
                bounded, saturated = -cap, True
            else:
                bounded = request
                integral[k] += error * h
            torque[k] += (bounded - torque[k]) * blend
        self.ticks += 1
        self.saturated_ticks += saturated
        return torque
