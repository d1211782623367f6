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

Sides are ``+1`` (pass with the obstacle on the robot's left, i.e. turn right),
``-1`` (obstacle on the right) or ``0`` (the obstacle does not block the way).
"""

from __future__ import annotations

import enum
import math
from typing import Any, ClassVar

from pydantic.dataclasses import dataclass as pdataclass

from iapf.core.clearance import Geometry, build_geometry
from iapf.core.control import Command, ControllerParams, polar_law
from iapf.core.declare import Offers, PlannerContext, PlannerDeclaration
from iapf.core.numerics import wrap_angle
from iapf.core.params import STRICT, param
from iapf.core.planning import ObstacleView, Output, Pose
from iapf.core.shield import Motion, Shield, ShieldParams

#: Two extents closer than this [rad] are a tie (the exact line): go right.
TIE = 1e-9


def blocking_side(
    x: float,
    y: float,
    goal: tuple[float, float],
    geo: Geometry,
    label: int,
    reach: float = math.inf,
) -> int:
    """Which way to pass cluster ``label`` from (x, y) toward ``goal``.

    The cluster's inflated members span an angle seen from the robot; if that span
    covers the goal direction, the robot passes on the side needing the smaller turn,
    which is the side the cluster is not on. A tie (the goal direction through the
    middle of the span, e.g. an obstacle on the exact start-goal line) goes right.

    A member moving across the goal direction is judged where it will be once the
    robot could get past it: the end of its capsule that its motion brings across the
    path recedes as fast as it moves, so a robot passing in front of it has to outrun
    it. ``reach`` [m] is how far the robot travels over the sweep's horizon, so a
    member's sweep across the goal direction, divided by ``reach``, is its speed
    across relative to the robot's, ``q``. The leading end, one inflated radius
    further on, is moved on to where a robot driving straight at it at full speed
    would meet it (the intercept of a point moving at ``q`` times the robot's speed).
    At ``q >= 1`` it is never met and the member is passed behind, on the side its
    motion leaves. With ``reach`` infinite (the default) every member is taken as it
    is swept.
    """
    heading = math.atan2(goal[1] - y, goal[0] - x)
    ux, uy = math.cos(heading), math.sin(heading)
    left, right = -math.inf, math.inf
    outrun: set[int] = set()  # +1 / -1: a member crossing leftward / rightward too fast
    for k in sorted(geo.members(label)):
        (cx, cy), (ex, ey) = geo.ends(k)  # a capsule spans at least what its ends span
        across = ux * (ey - cy) - uy * (ex - cx)  # its sweep across, > 0 toward the left
        q = abs(across) / reach
        if q >= 1.0:
            outrun.add(1 if across > 0.0 else -1)
        elif across != 0.0:
            sign = 1.0 if across > 0.0 else -1.0
            wx, wy = -uy * sign, ux * sign  # the direction it moves across
            ahead = q * _meeting_travel(ex - x, ey - y, wx, wy, geo.inflated[k], q)
            ex, ey = ex + wx * ahead, ey + wy * ahead
        for px, py in ((cx, cy), (ex, ey)):
            dist = math.hypot(px - x, py - y)
            phi = wrap_angle(math.atan2(py - y, px - x) - heading)
            half = math.asin(min(1.0, geo.inflated[k] / max(dist, 1e-9)))
            left = max(left, phi + half)
            right = min(right, phi - half)
    if right > 0.0 or left < 0.0:
        return 0
    if len(outrun) == 1:
        return outrun.pop()  # moving left: pass on its right, behind it
    if abs(left + right) <= TIE:
        return 1
    return 1 if left > -right else -1


def _meeting_travel(px: float, py: float, wx: float, wy: float, inflated: float, q: float) -> float:
    """How far [m] a robot at the origin, driving straight at full speed, travels to meet
    the point one ``inflated`` radius beyond (px, py) along the unit direction (wx, wy),
    which that point moves along at ``q`` (< 1) times the robot's speed.

    The meeting after travel ``s`` solves ``|p + q s w| = s``, i.e.
    ``(1 - q²) s² - 2 q (p·w) s - |p|² = 0``; its positive root.
    """
    mx, my = px + wx * inflated, py + wy * inflated
    toward = q * (mx * wx + my * wy)
    return (toward + math.sqrt(toward * toward + (1.0 - q * q) * (mx * mx + my * my))) / (
        1.0 - q * q
    )


class Mode(enum.Enum):
    """What ``iapf-robust`` follows: its field, or an obstacle boundary."""

    FIELD = "field"
    FOLLOW = "follow"


class Escape:
    """Detects a stall from progress and follows a boundary until past it (Bug2-like).

    A stall is ``params.stall_window`` seconds without the best goal distance improving
    by ``params.stall_progress``. The robot then keeps the nearest obstacle on one hand
    (the side already chosen for its cluster, else the right-turn default) at
    ``params.follow_clearance``, moving to a new wall only when one comes up ahead on
    that hand, until it is ``params.exit_gain`` closer to the goal than at the stall.
    """

    def __init__(self, params: Any, reach: float = math.inf) -> None:
        self.params = params
        self.reach = reach  # [m], as blocking_side takes it
        self.mode = Mode.FIELD
        self.best = math.inf
        self.since = 0.0
        self.stall_rho = math.inf
        self.hand = 1
        self.wall = -1
        self.follow_since = 0.0
        self.escapes = 0

    @property
    def following(self) -> bool:
        """True while following a boundary."""
        return self.mode is Mode.FOLLOW

    def steer(
        self,
        pose: Pose,
        rho: float,
        goal: tuple[float, float],
        geo: Geometry,
        force: tuple[float, float],
        sides: dict[frozenset[int], int],
    ) -> tuple[float, float]:
        """The force to follow: the field's, or the boundary-following one."""
        p, t = self.params, pose.t
        if self.mode is Mode.FIELD:
            if rho < self.best - p.stall_progress:
                self.best, self.since = rho, t
            # Within approach_radius of the goal the polar law slows the robot (v = k_ρ ρ):
            # slow progress there is the approach, not a stall.
            if t - self.since < p.stall_window or not geo.centres or rho < p.approach_radius:
                return force
            self._start(pose, rho, goal, geo, sides)
        if rho < self.stall_rho - p.exit_gain:
            self.mode, self.best, self.since = Mode.FIELD, rho, t
            return force
        if t - self.follow_since > p.follow_limit:
            self.hand, self.follow_since = -self.hand, t
        return self._follow(pose.x, pose.y, geo)

    def _start(
        self,
        pose: Pose,
        rho: float,
        goal: tuple[float, float],
        geo: Geometry,
        sides: dict[frozenset[int], int],
    ) -> None:
        self.mode = Mode.FOLLOW
        self.escapes += 1
        self.stall_rho = rho
        self.follow_since = pose.t
        candidates = geo.near(pose.x, pose.y) or range(len(geo.centres))
        self.wall = min(candidates, key=lambda k: geo.clearance(k, pose.x, pose.y))
        label = geo.cluster[self.wall]
        side = sides.get(geo.members(label)) or blocking_side(
            pose.x, pose.y, goal, geo, label, self.reach
        )
        self.hand = side if side != 0 else 1

    def _follow(self, x: float, y: float, geo: Geometry) -> tuple[float, float]:
        tx, ty, nx, ny, d = self._frame(self.wall, x, y, geo)
        for k in geo.near(x, y):
            if k == self.wall:
                continue
            dk = geo.clearance(k, x, y)
            cx, cy = geo.closest(k, x, y)
            ahead = (cx - x) * tx + (cy - y) * ty > 0.0
            on_hand = self.hand * (tx * (cy - y) - ty * (cx - x)) > 0.0
            if dk < max(d, self.params.follow_clearance) and ahead and on_hand:
                self.wall = k  # a new wall ahead on the same hand: keep it there
                tx, ty, nx, ny, d = self._frame(k, x, y, geo)
        hold = self.params.follow_clearance
        correction = max(-1.0, min(1.0, (hold - d) / hold))
        fx, fy = tx + 1.5 * correction * nx, ty + 1.5 * correction * ny
        for k in geo.near(x, y):
            # Any other obstacle closer than the held clearance pushes back, so a
            # passable gap between the wall and it is driven through its middle.
            dk = geo.clearance(k, x, y)
            if k == self.wall or dk >= hold:
                continue
            cx, cy = geo.closest(k, x, y)
            dist = max(math.hypot(x - cx, y - cy), 1e-9)
            push = 1.5 * min(1.0, (hold - dk) / hold)
            fx += push * (x - cx) / dist
            fy += push * (y - cy) / dist
        return fx, fy

    def _frame(
        self, k: int, x: float, y: float, geo: Geometry
    ) -> tuple[float, float, float, float, float]:
        """Tangent (with the wall on ``hand``), outward normal and clearance of wall k."""
        cx, cy = geo.closest(k, x, y)
        dist = max(math.hypot(x - cx, y - cy), 1e-9)
        nx, ny = (x - cx) / dist, (y - cy) / dist
        return -self.hand * ny, self.hand * nx, nx, ny, dist - geo.inflated[k]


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
