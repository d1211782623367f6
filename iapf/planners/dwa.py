"""``dwa``: the dynamic window approach (Fox, Burgard and Thrun, 1997), a command planner.

Every ``replan`` seconds the planner searches the *dynamic window*: the velocities
``(v, ω)`` reachable within one replanning period from the current command under the
acceleration limits, intersected with the velocity limits (all from the robot spec,
``RobotSpec.motion``: ``v_max``, ``ω_max``, and the wheels' ``|v| + |ω| track/2 <=
max_wheel_speed · wheel_radius`` with the track the wheels are commanded with).
Each candidate arc is rolled out over ``horizon`` seconds against the obstacles'
predicted positions (constant velocity); arcs that touch an obstacle, or that could
not stop before the nearest one (``v > sqrt(2 d a_v)``, the paper's
admissible velocities), are dropped. The rest are scored with the paper's objective

    G(v, ω) = α · heading + β · dist + γ · velocity

(each term normalised over the window) and the best is sent. Clearance is measured
from obstacle surfaces to the robot's footprint. The robot never reverses: DWA as
published searches ``v >= 0``.
"""

from __future__ import annotations

import math
from typing import ClassVar

import numpy as np
from pydantic.dataclasses import dataclass as pdataclass

from iapf.core.control import Command, ControllerParams
from iapf.core.declare import Offers, PlannerContext, PlannerDeclaration
from iapf.core.numerics import wrap_angle
from iapf.core.params import STRICT, param
from iapf.core.planning import ObstacleView, Output, Pose
from iapf.core.shield import Motion
from iapf.core.spatial import within


@pdataclass(frozen=True, config=STRICT)
class DwaParams:
    """Parameters of ``dwa`` (weights after Fox et al. 1997, Sec. 4)."""

    replan: float = param(0.1, "s", "Replanning period; the command is held in between", gt=0)
    horizon: float = param(2.0, "s", "Time over which the heading is predicted", gt=0)
    dist_cap: float = param(2.0, "m", "dist: path length looked along each arc", gt=0)
    dist_step: float = param(0.05, "m", "Spacing of the points checked along an arc", gt=0)
    samples_v: int = param(9, "1", "Linear velocities sampled across the window", ge=2)
    samples_omega: int = param(21, "1", "Turn rates sampled across the window", ge=2)
    heading_weight: float = param(0.6, "1", "α: alignment with the goal at the arc's end", ge=0)
    clearance_weight: float = param(0.4, "1", "β: clearance along the arc", ge=0)
    velocity_weight: float = param(0.2, "1", "γ: forward speed", ge=0)
    safety: float = param(0.05, "m", "Margin added to the robot's footprint", ge=0)


class DwaPlanner:
    """The dynamic window approach; one instance per run (it keeps the held command)."""

    name = "dwa"
    output: ClassVar[Output] = "command"

    def __init__(
        self,
        motion: Motion,
        controller: ControllerParams,
        params: DwaParams | None = None,
        circle: float | None = None,
    ) -> None:
        self.params = params or DwaParams()
        #: Speed, acceleration and wheel limits, and the outline (the robot spec's).
        self.motion = motion
        #: The circle kept clear when the robot has no box (``circle`` if given, else
        #: the bounding circle).
        self.footprint = motion.footprint if circle is None else circle
        #: A box footprint, checked along each arc at its heading (None: the circle).
        box = motion.box
        self.box = box if box is not None and box.is_box else None
        #: Goal tolerance and k_rho (slowing near the end).
        self.controller = controller
        self._held = Command(0.0, 0.0)
        self._next = 0.0

    def window(self, v: float, omega: float) -> tuple[np.ndarray, np.ndarray]:
        """Candidate (v, ω) pairs (flat arrays) reachable within one replan period."""
        p, m = self.params, self.motion
        dv, dw = m.a_max * p.replan, m.alpha_max * p.replan
        vs = np.linspace(max(0.0, v - dv), min(m.v_max, v + dv), p.samples_v)
        ws = np.linspace(
            max(-m.omega_max, omega - dw), min(m.omega_max, omega + dw), p.samples_omega
        )
        grid_v, grid_w = np.meshgrid(vs, ws, indexing="ij")
        vv, ww = grid_v.ravel(), grid_w.ravel()
        # The wheels: each wheel's rim speed |v ± ω·track/2| stays within its limit.
        ok = np.abs(vv) + np.abs(ww) * m.half_track <= m.rim_speed + 1e-12
        return vv[ok], ww[ok]

    def command(self, pose: Pose, goal: tuple[float, float], obstacles: ObstacleView) -> Command:
        """The held command, or a new one at each replanning instant."""
        if pose.t + 1e-9 < self._next:
            return self._held
        self._next = pose.t + self.params.replan
        self._held = self.choose(pose, goal, obstacles)
        return self._held

    def choose(
        self,
        pose: Pose,
        goal: tuple[float, float],
        obstacles: ObstacleView,
        rho: float | None = None,
    ) -> Command:
        """Search the dynamic window once (Fox et al. 1997, Sec. 3-4); ``rho`` [m] is the
        distance that slows the robot near the end (default: to ``goal``; a follower
        aiming at a point of a route gives the distance to the route's end)."""
        p = self.params
        if rho is None:
            rho = math.hypot(goal[0] - pose.x, goal[1] - pose.y)
        v, w = self.window(pose.v, pose.omega)
        if len(v) == 0 or rho <= self.controller.goal_tolerance:
            return Command(0.0, 0.0)
        # dist: path length along each candidate's curvature before it meets an obstacle.
        length = np.arange(1, math.ceil(p.dist_cap / p.dist_step) + 1) * p.dist_step  # (M,)
        curvature = w / np.maximum(v, 1e-3)
        xs, ys, ths = _arc(pose, curvature[:, None] * length[None, :], length[None, :], curvature)
        when = np.minimum(length[None, :] / np.maximum(v[:, None], 1e-3), p.horizon)
        hit = self._clearance(xs, ys, when, obstacles, ths) <= 0.0  # (N, M)
        dist = np.where(hit.any(axis=1), length[np.argmax(hit, axis=1)] - p.dist_step, p.dist_cap)
        admissible = v <= np.sqrt(2.0 * np.maximum(dist, 0.0) * self.motion.a_max)
        if self.box is None:
            # A pure turn (v = 0) never meets a circle, however close it stands.
            admissible |= v <= 1e-9
        else:
            # A box: the command is held for one replan period before braking starts,
            # so that stretch counts against the room; it sweeps its corners as it
            # turns, so it must also stop turning before the heading at which the arc
            # meets an obstacle; and a pure turn is admissible only while the headings
            # it sweeps, stopping included, stay clear.
            room = np.maximum(dist - v * p.replan, 0.0)
            admissible = v <= np.sqrt(2.0 * room * self.motion.a_max)
            turn_room = np.maximum(np.abs(curvature) * dist - np.abs(w) * p.replan, 0.0)
            admissible &= np.abs(w) <= np.sqrt(2.0 * turn_room * self.motion.alpha_max)
            admissible = np.where(v <= 1e-9, self._spin_clear(pose, w, obstacles), admissible)
        # heading: alignment with the goal after one horizon of the command.
        end_x, end_y, end_theta = _arc(pose, w * p.horizon, v * p.horizon, curvature)
        bearing = np.arctan2(goal[1] - end_y, goal[0] - end_x)
        heading = np.abs(wrap_angle(bearing - end_theta))
        score = (
            p.heading_weight * (1.0 - heading / math.pi)
            + p.clearance_weight * dist / p.dist_cap
            + p.velocity_weight * v / self.motion.v_max
        )
        best = int(np.argmax(np.where(admissible, score, -np.inf)))
        if self.box is not None and not admissible.any():
            # Nothing is admissible: brake hardest, the slowest and least turning
            # candidate (a box that turns sweeps its corners).
            best = int(np.lexsort((np.abs(w), v))[0])
        # Near the goal, slow so the robot does not circle it: v <= k_ρ ρ (as Eq. 13 does).
        speed = min(float(v[best]), self.controller.k_rho * rho)
        return Command(speed, float(w[best]))

    def _clearance(
        self,
        xs: np.ndarray,
        ys: np.ndarray,
        t: np.ndarray,
        view: ObstacleView,
        thetas: np.ndarray | None = None,
    ) -> np.ndarray:
        """Clearance of each point (the robot there, at heading ``thetas``) from every
        obstacle, moved on by ``t`` [s] [m], the minimum over obstacles (shape of ``xs``)."""
        if view.size == 0:
            return np.full(xs.shape, np.inf)
        c = np.asarray(view.centres, dtype=float)
        vel = np.asarray(view.velocities, dtype=float)
        if self.box is not None and thetas is not None:
            return self._box_clearance(xs, ys, thetas, t, c, vel, view)
        r = np.asarray(view.radii, dtype=float) + self.footprint + self.params.safety
        # Only obstacles that can come within reach of the arcs matter.
        hx, hy = float(xs[:, 0].mean()), float(ys[:, 0].mean())
        span = float(np.max(np.hypot(xs - hx, ys - hy)))
        drift = np.hypot(vel[:, 0], vel[:, 1]) * float(np.max(t))
        keep = np.hypot(c[:, 0] - hx, c[:, 1] - hy) - r - drift <= span + 0.1
        c, vel, r = c[keep], vel[keep], r[keep]
        best = np.full(xs.shape, np.inf)
        for k in range(len(r)):
            ox = c[k, 0] + vel[k, 0] * t
            oy = c[k, 1] + vel[k, 1] * t
            best = np.minimum(best, np.hypot(xs - ox, ys - oy) - r[k])
        return best

    def _spin_clear(self, pose: Pose, w: np.ndarray, view: ObstacleView) -> np.ndarray:
        """Whether turning in place at each ``w`` for one horizon, then stopping at the
        angular acceleration limit, keeps the box clear, or, inside the safety margin
        already, no closer than now (shape of ``w``)."""
        p = self.params
        sweep = np.abs(w) * p.horizon + w**2 / (2.0 * self.motion.alpha_max)
        fractions = np.linspace(0.0, 1.0, 9)
        headings = pose.theta + np.sign(w)[:, None] * sweep[:, None] * fractions[None, :]
        xs = np.full(headings.shape, pose.x)
        ys = np.full(headings.shape, pose.y)
        gaps = self._clearance(xs, ys, np.zeros(headings.shape), view, headings)
        clear: np.ndarray = gaps.min(axis=1) >= np.minimum(gaps[:, 0], 0.0)
        return clear

    def _box_clearance(
        self,
        xs: np.ndarray,
        ys: np.ndarray,
        thetas: np.ndarray,
        t: np.ndarray,
        c: np.ndarray,
        vel: np.ndarray,
        view: ObstacleView,
    ) -> np.ndarray:
        """:meth:`_clearance` for a box footprint: its gap at each arc pose, less safety."""
        box = self.box
        assert box is not None
        r = np.asarray(view.radii, dtype=float) + self.params.safety
        hx, hy = float(xs[:, 0].mean()), float(ys[:, 0].mean())
        span = float(np.max(np.hypot(xs - hx, ys - hy)))
        drift = np.hypot(vel[:, 0], vel[:, 1]) * float(np.max(t))
        keep = np.hypot(c[:, 0] - hx, c[:, 1] - hy) - r - box.radius - drift <= span + 0.1
        c, vel, r = c[keep], vel[keep], r[keep]
        if not len(r):
            return np.full(xs.shape, np.inf)
        if vel.any():
            centres = c + vel * t[..., None, None]  # moved on by t
            gaps: np.ndarray = box.gaps(xs, ys, thetas, centres, r).min(axis=-1)
            return gaps
        return self._still_box_clearance(xs, ys, thetas, c, r)

    def _still_box_clearance(
        self, xs: np.ndarray, ys: np.ndarray, thetas: np.ndarray, c: np.ndarray, r: np.ndarray
    ) -> np.ndarray:
        """:meth:`_box_clearance` among still obstacles, for the pairs of a pose and an
        obstacle within reach of the box's bounding circle only (a KD-tree finds them).

        Exact wherever the box touches or overlaps an obstacle (the gap <= 0: then the
        obstacle is within reach); elsewhere the gap to the nearest obstacle within
        reach, or ``inf`` with none, which like the true gap is > 0. The callers ask
        only whether a gap is <= 0 and compare gaps below 0, so they decide alike, to
        the last bit, at a fraction of the cost of every pose against every obstacle
        (in BARN, 189 arcs of 40 poses against about 100 cylinders each replan).
        """
        box = self.box
        assert box is not None
        points = np.column_stack((xs.ravel(), ys.ravel()))
        pose, disc = within(points, c, box.radius + float(r.max()))
        best = np.full(points.shape[0], np.inf)
        if len(pose):
            # box_disc_gap's arithmetic, disc by disc: (outside + inside - 0) - r.
            gap = (
                box.gaps(
                    points[pose, 0],
                    points[pose, 1],
                    thetas.ravel()[pose],
                    c[disc][:, None, :],
                    [0.0],
                )[:, 0]
                - r[disc]
            )
            np.minimum.at(best, pose, gap)
        return best.reshape(xs.shape)


def _arc(
    pose: Pose, turn: np.ndarray, length: np.ndarray, curvature: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Pose after path length ``length`` along a circle of ``curvature`` [1/m] that
    turns by ``turn`` [rad] (a straight line where the curvature is ~0)."""
    k = curvature if turn.ndim == 1 else curvature[:, None]
    theta = pose.theta + turn
    straight = np.abs(k) < 1e-9
    k_safe = np.where(straight, 1.0, k)
    dx = np.where(
        straight, length * math.cos(pose.theta), (np.sin(theta) - math.sin(pose.theta)) / k_safe
    )
    dy = np.where(
        straight, length * math.sin(pose.theta), -(np.cos(theta) - math.cos(pose.theta)) / k_safe
    )
    return pose.x + dx, pose.y + dy, theta


def make(context: PlannerContext[DwaParams]) -> DwaPlanner:
    """Factory: ``dwa`` for one run, its limits and outline from the robot spec
    (``RobotSpec.motion``), its parameters from the scenario's ``planners.dwa``."""
    return DwaPlanner(context.robot.motion(context.controller), context.controller, context.params)


DWA: PlannerDeclaration[DwaParams] = PlannerDeclaration(
    "dwa",
    make,
    DwaParams,
    "command",
    Offers(sizes=True, moving=True),
    "The dynamic window approach (Fox et al. 1997), the footprint checked along each arc.",
)
