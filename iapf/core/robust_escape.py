"""The side choice and the boundary-following escape of ``iapf-robust``.

Sides are ``+1`` (pass with the obstacle on the robot's left, i.e. turn right),
``-1`` (obstacle on the right) or ``0`` (the obstacle does not block the way).
"""

from __future__ import annotations

import enum
import math
from typing import Any

from iapf.core.clearance import Geometry
from iapf.core.numerics import wrap_angle
from iapf.core.planning import Pose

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
