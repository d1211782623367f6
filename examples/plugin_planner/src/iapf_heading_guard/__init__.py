"""``heading-guard``: a command planner that heads for the goal and slows near obstacles.

An example of iapf's planner contract (``iapf.core.planning``) from outside the
package. Each control step it sees the robot's pose, the goal and every obstacle's
centre, radius and velocity, and returns ``(v [m/s], ω [rad/s])``:

1. Each obstacle is looked at where it will be ``horizon`` seconds later (centre plus
   velocity times horizon), so the robot steers around where a moving one is going.
2. The wanted direction is the unit vector to the goal plus, for each obstacle whose
   surface is nearer than ``look_ahead``, a push away from it and along it (on the
   side facing the goal), both growing from 0 at ``look_ahead`` to 1 at contact. The
   sideways part passes an obstacle that sits exactly on the line to the goal,
   where a push straight back would only cancel the pull.
3. ``ω = k_turn · α`` toward that direction; ``v = v_max · max(0, cos α)``, scaled
   down by the clearance to the nearest obstacle ahead (zero at ``stop_clearance``)
   and by ``k_goal · distance`` near the goal. Both are saturated to the scenario's
   limits (``controller.v_max``, ``controller.omega_max``), and the loop saturates
   them again.

Clearances are surface to surface: ``|q - c| - radius - footprint_radius``.
"""

from __future__ import annotations

import math
from typing import ClassVar

from pydantic.dataclasses import dataclass

from iapf.api import (
    STRICT,
    Command,
    ObstacleView,
    Offers,
    Output,
    PlannerContext,
    PlannerDeclaration,
    Pose,
    param,
)

NAME = "heading-guard"


@dataclass(frozen=True, config=STRICT)
class GuardParams:
    """Gains and distances of the heading guard (chosen for the paper's scenes)."""

    k_turn: float = param(3.0, "1/s", "Turn-rate gain on the heading error", gt=0)
    k_goal: float = param(0.5, "1/s", "Speed limit k_goal·distance near the goal", gt=0)
    look_ahead: float = param(
        1.2, "m", "Surface distance under which an obstacle bends the heading", gt=0
    )
    slow_distance: float = param(
        0.8, "m", "Surface distance ahead under which the robot slows down", gt=0
    )
    stop_clearance: float = param(0.05, "m", "Clearance ahead at which v reaches 0", ge=0)
    horizon: float = param(1.0, "s", "Moving obstacles are seen this far ahead in time", ge=0)


class HeadingGuard:
    """The planner: see the module docstring.

    Parameters
    ----------
    footprint
        Radius of the robot's bounding circle [m].
    v_max, omega_max
        Speed and turn-rate limits [m/s], [rad/s].
    params
        Gains and distances.
    """

    name = NAME
    output: ClassVar[Output] = "command"

    def __init__(
        self, footprint: float, v_max: float, omega_max: float, params: GuardParams
    ) -> None:
        self.footprint = footprint
        self.v_max = v_max
        self.omega_max = omega_max
        self.params = params

    def command(self, pose: Pose, goal: tuple[float, float], obstacles: ObstacleView) -> Command:
        """``(v, ω)`` for the next control period."""
        p = self.params
        gx, gy = goal[0] - pose.x, goal[1] - pose.y
        distance = math.hypot(gx, gy)
        if distance == 0.0:
            return Command(0.0, 0.0)
        ux, uy = gx / distance, gy / distance
        wx, wy = ux, uy
        hx, hy = math.cos(pose.theta), math.sin(pose.theta)
        ahead = math.inf
        for (cx, cy), radius, (vx, vy) in zip(
            obstacles.centres, obstacles.radii, obstacles.velocities, strict=True
        ):
            ox, oy = pose.x - (cx + vx * p.horizon), pose.y - (cy + vy * p.horizon)
            centre = max(math.hypot(ox, oy), 1e-9)
            surface = centre - radius - self.footprint
            nx, ny = ox / centre, oy / centre  # away from the obstacle
            if nx * hx + ny * hy < 0.0:  # the obstacle is ahead
                ahead = min(ahead, surface)
            if surface < p.look_ahead:
                weight = min(1.0, (p.look_ahead - surface) / p.look_ahead)
                side = 1.0 if (-ny * ux + nx * uy) >= 0.0 else -1.0  # the side facing the goal
                wx += weight * (nx - side * ny)
                wy += weight * (ny + side * nx)
        turn = math.atan2(wy, wx) - pose.theta
        alpha = math.atan2(math.sin(turn), math.cos(turn))  # wrapped to (-π, π]
        omega = max(-self.omega_max, min(self.omega_max, p.k_turn * alpha))
        room = (ahead - p.stop_clearance) / (p.slow_distance - p.stop_clearance)
        v = self.v_max * max(0.0, math.cos(alpha)) * max(0.0, min(1.0, room))
        return Command(min(v, p.k_goal * distance), omega)


def make_planner(context: PlannerContext[GuardParams]) -> HeadingGuard:
    """The factory: the robot's footprint and the controller's limits from the run's
    context, the parameters from the scenario's ``planners: heading-guard:`` section
    (:class:`GuardParams`' defaults where it gives none)."""
    ctrl = context.controller
    return HeadingGuard(context.robot.footprint_radius, ctrl.v_max, ctrl.omega_max, context.params)


#: The declaration the ``iapf.planners`` entry point ``heading-guard`` names.
DECLARATION: PlannerDeclaration[GuardParams] = PlannerDeclaration(
    NAME,
    make_planner,
    GuardParams,
    "command",
    Offers(sizes=True, moving=True),
    "Heads for the goal, bends away from near obstacles and slows by the clearance ahead.",
)
