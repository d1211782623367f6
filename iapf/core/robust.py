"""``iapf-robust``: a size-aware potential field with a side-consistent deflection and
a boundary-following escape from the minima that remain.

The paper's IAPF (Eq. 4-9) sees obstacle centres only, always deflects toward +x/+y
(ψ, Eq. 5), joins any two obstacles closer than 2r with a virtual obstacle, and uses
one influence radius for every scene. This planner keeps the idea (attraction, a
repulsive cone per obstacle, a deflection that carries the robot round, virtual
obstacles for pairs) and repairs each of those points:

1. **Sizes and motion.** Every distance is a clearance (:mod:`iapf.core.clearance`):
   to the obstacle's surface, minus the robot's footprint and a safety margin. A
   moving obstacle occupies the capsule it sweeps over ``sweep_horizon`` seconds, so
   the field keeps out of its path and sees a closing gap as closed.
2. **Deflection away from the obstacle.** Near an obstacle that blocks the way to the
   goal a tangential push turns the robot toward the side the obstacle is *not* on
   (the side of the smaller turn, judged on the whole cluster); on the exact line the
   tie goes to the right. An obstacle moving across the goal direction is judged
   where it will be once the robot has outrun it, so a fast or deep crossing is
   passed behind, on the side its motion leaves. The side is kept while
   the robot stays inside the cluster's influence and the cluster keeps its members,
   so it cannot chatter.
3. **Virtual obstacles only for gaps the robot cannot pass.** Obstacles whose inflated
   discs touch form a cluster: the deflection goes round the cluster as a whole, and
   no cone is ever placed over free space or the goal.
4. **Influence scaled to the free space.** Each obstacle's influence radius is half
   the narrowest passable corridor beside it, clipped to a range, and ends before the
   goal.
5. **Escape.** If the best goal distance stops improving (a stall), the robot follows
   the nearest obstacle's boundary, on the side chosen in 2, until it is closer to the
   goal than where it stalled (Bug2-like), then returns to the field.

The planner outputs a command: it forms the force above, applies the paper's polar
law (Eq. 11-14), and sends the result through a collision shield
(:mod:`iapf.core.shield`) that rolls it out against the obstacles' predicted motion
and replaces it with the nearest safe command when it would end in contact. It keeps
per-run state (the sides chosen, the escape mode) and is built per run by
:func:`make`.
"""

from __future__ import annotations

import math
from typing import ClassVar

from pydantic.dataclasses import dataclass as pdataclass

from iapf.core.clearance import Geometry, build_geometry
from iapf.core.control import Command, ControllerParams, polar_law
from iapf.core.declare import Offers, PlannerContext, PlannerDeclaration
from iapf.core.params import STRICT, param
from iapf.core.planning import ObstacleView, Output, Pose
from iapf.core.robust_escape import Escape, blocking_side
from iapf.core.shield import Motion, Shield, ShieldParams


@pdataclass(frozen=True, config=STRICT)
class RobustParams:
    """Parameters of ``iapf-robust`` (tuned on the study's seed ranges 1000, 1020, 1040,
    1060 and 1080, i.e. scene seeds 1001-1092, kinematic plant; docs/planners.md)."""

    safety: float = param(0.05, "m", "Clearance margin added to the robot's footprint", ge=0)
    influence_min: float = param(0.3, "m", "Smallest influence radius (from the surface)", gt=0)
    influence_max: float = param(1.0, "m", "Largest influence radius (from the surface)", gt=0)
    tangential: float = param(1.5, "1", "Tangential push relative to the radial one", ge=0)
    push_cap: float = param(8.0, "1", "Cap of one obstacle's push (attraction = 1)", gt=0)
    stall_window: float = param(2.0, "s", "A stall: no progress for this long", gt=0)
    stall_progress: float = param(0.1, "m", "Progress that counts against a stall", gt=0)
    approach_radius: float = param(
        0.8, "m", "No stall is declared this close to the goal (the final approach)", ge=0
    )
    follow_clearance: float = param(0.25, "m", "Clearance kept while following a boundary", gt=0)
    exit_gain: float = param(0.3, "m", "Leave the boundary this much closer than the stall", gt=0)
    follow_limit: float = param(40.0, "s", "Reverse the follow direction after this long", gt=0)
    approach_speed: float = param(
        0.2, "m/s", "Floor of the forward speed (times cos α) on the final approach", ge=0
    )
    sweep_horizon: float = param(
        4.0, "s", "A moving obstacle occupies its path over this long ahead", ge=0
    )


def _push(d: float, reach: float, cap: float) -> float:
    """Radial push ``reach/d - 1`` (zero at the influence edge, 1 half-way), capped."""
    if d >= reach:
        return 0.0
    return min(reach / max(d, 1e-6) - 1.0, cap)


class RobustPlanner:
    """``iapf-robust`` (see the module docstring); one instance per run."""

    name = "iapf-robust"
    output: ClassVar[Output] = "command"

    def __init__(
        self,
        footprint: float,
        controller: ControllerParams,
        motion: Motion,
        params: RobustParams | None = None,
        shield_params: ShieldParams | None = None,
    ) -> None:
        self.params = params or RobustParams()
        self.shield = Shield(motion, shield_params)
        self.footprint = footprint
        self.controller = controller
        # How far the robot travels over the sweep's horizon: the scale a moving
        # obstacle's sweep across the goal direction is judged against (blocking_side).
        h = self.params.sweep_horizon
        self.reach = self.shield.motion.v_max * h if h > 0.0 else math.inf
        self.escape = Escape(self.params, self.reach)
        self._sides: dict[frozenset[int], int] = {}
        self._geometry: Geometry | None = None
        self._geometry_key: object = None

    def geometry(self, goal: tuple[float, float], obstacles: ObstacleView) -> Geometry:
        """The inflated (and swept) obstacles of this instant, rebuilt only when they
        change."""
        key = (obstacles.centres, obstacles.radii, obstacles.velocities, goal)
        if self._geometry is None or key != self._geometry_key:
            p = self.params
            h = p.sweep_horizon
            sweeps = [(h * vx, h * vy) for vx, vy in obstacles.velocities]
            self._geometry = build_geometry(
                obstacles.centres,
                obstacles.radii,
                self.footprint,
                p.safety,
                (p.influence_min, p.influence_max),
                goal,
                sweeps,
            )
            self._geometry_key = key
        return self._geometry

    def field(
        self, x: float, y: float, goal: tuple[float, float], geo: Geometry
    ) -> tuple[float, float]:
        """Force of the field at (x, y): unit attraction plus each obstacle's push."""
        p = self.params
        gx, gy = goal[0] - x, goal[1] - y
        rho = math.hypot(gx, gy)
        fx, fy = gx / max(rho, 1e-9), gy / max(rho, 1e-9)
        near = geo.near(x, y)
        # Sides are kept per set of members: a cluster that gains or loses one (a gap
        # closing or opening) is a new obstacle to pass, and its side is chosen afresh.
        active = {
            geo.members(geo.cluster[k]) for k in near if geo.clearance(k, x, y) < geo.influence[k]
        }
        for group in list(self._sides):
            if group not in active:
                del self._sides[group]  # left the cluster's influence: choose afresh next time
        for k in near:
            d = geo.clearance(k, x, y)
            push = _push(d, geo.influence[k], p.push_cap)
            if push == 0.0:
                continue
            cx, cy = geo.closest(k, x, y)
            dist = max(math.hypot(x - cx, y - cy), 1e-9)
            nx, ny = (x - cx) / dist, (y - cy) / dist
            fx += push * nx
            fy += push * ny
            label = geo.cluster[k]
            group = geo.members(label)
            if group not in self._sides:
                self._sides[group] = blocking_side(x, y, goal, geo, label, self.reach)
            side = self._sides[group]
            ahead = -(nx * gx + ny * gy) / max(rho, 1e-9)  # > 0: obstacle toward the goal
            if side != 0 and ahead > -0.2:
                # side +1: pass with the obstacle on the left (turn right), i.e. the
                # tangent (-n_y, n_x) round the cluster's hub; side -1: the opposite.
                hx, hy = geo.hubs[label]
                hub = max(math.hypot(x - hx, y - hy), 1e-9)
                tx, ty = -side * (y - hy) / hub, side * (x - hx) / hub
                inward = tx * nx + ty * ny
                if inward < 0.0:
                    # Round the hub, but never into this member: slide along its surface.
                    tx, ty = tx - inward * nx, ty - inward * ny
                fx += p.tangential * push * tx
                fy += p.tangential * push * ty
        return fx, fy

    def command(self, pose: Pose, goal: tuple[float, float], obstacles: ObstacleView) -> Command:
        """The polar law (Eq. 11-14) on this planner's force, through the shield."""
        geo = self.geometry(goal, obstacles)
        x, y = pose.x, pose.y
        rho = math.hypot(goal[0] - x, goal[1] - y)
        fx, fy = self.field(x, y, goal, geo)
        fx, fy = self.escape.steer(pose, rho, goal, geo, (fx, fy), self._sides)
        v, omega = polar_law(x, y, pose.theta, fx, fy, goal, self.controller)
        p = self.params
        if v > 0.0 and rho > self.controller.goal_tolerance:
            # Eq. 13's v = k_ρ ρ cos α crawls over the last metre (a moving obstacle can
            # arrive first); keep at least approach_speed·cos α while facing the goal.
            cos_alpha = v / max(self.controller.k_rho * rho, 1e-9)
            v = max(v, min(p.approach_speed, self.controller.v_max) * cos_alpha)
        # No slowing near obstacles: a robot that crawls through a gap gives a moving
        # obstacle the time to close it. The shield keeps it clear instead.
        return self.shield.filter(pose, Command(v, omega), obstacles)


def make(context: PlannerContext[RobustParams]) -> RobustPlanner:
    """Factory: ``iapf-robust`` for one run, its limits from the robot spec
    (``RobotSpec.motion``), its parameters from the scenario's ``planners.iapf-robust``."""
    robot, ctrl = context.robot, context.controller
    # A box footprint: the field keeps its inscribed circle clear (the robot can pass
    # wherever that fits at some heading) and the shield checks the box itself.
    return RobustPlanner(robot.footprint.inscribed, ctrl, robot.motion(ctrl), context.params)


ROBUST: PlannerDeclaration[RobustParams] = PlannerDeclaration(
    "iapf-robust",
    make,
    RobustParams,
    "command",
    Offers(sizes=True, moving=True),
    "A size-aware field with swept moving obstacles, an escape and a collision shield.",
)
