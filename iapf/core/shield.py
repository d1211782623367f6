"""A collision shield for command planners: the nearest command that stays clear.

A potential field answers *where* to go from the obstacles of this instant; it cannot
see that a moving obstacle will be where the robot is going, nor that a gap is
closing while the robot is in it. The shield checks each command the planner wants
against the obstacles' predicted motion before it is sent:

1. roll the robot out over ``horizon`` seconds: the command is approached from the
   one applied last at the acceleration limits (as :mod:`iapf.sim.limits` applies
   it), then held; the obstacles move at their current velocity
   (:mod:`iapf.world.motion`'s model);
2. a command is *safe* when the robot's clearance (centre to surface, minus the
   footprint) never falls below ``margin`` over the roll-out, or, when it is
   already closer than that, never falls below what it is now;
3. the wanted command is sent if it is safe; otherwise the nearest safe one of a grid
   over the velocity limits (reversing included: backing away is the only escape
   from an obstacle that comes head-on while the robot turns); if none is safe, the
   one whose clearance stays largest. With ``keep_direction`` the nearest safe one is
   taken among those that travel the way the wanted one does (forward or back) when
   any of them is safe: a follower whose wanted command cuts a corner too close, and
   is sent backwards instead, asks again for the same corner once it has backed off,
   and is sent back again; turning on the spot or creeping forward round the corner
   lets it through.

This is the admissible-velocity test of the dynamic window approach (Fox et al. 1997)
used as a filter rather than as a planner: the field keeps choosing the route, and
the shield only overrides it when the next ``horizon`` seconds would end in contact.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray
from pydantic.dataclasses import dataclass as pdataclass

from iapf.core.clearance import SCAN_UP_TO
from iapf.core.control import Command
from iapf.core.footprint import Footprint
from iapf.core.params import STRICT, param
from iapf.core.planning import ObstacleView, Pose

FloatArray = NDArray[np.float64]


@pdataclass(frozen=True, config=STRICT)
class ShieldParams:
    """Parameters of the collision shield."""

    horizon: float = param(1.5, "s", "Roll-out of each command", gt=0)
    step: float = param(0.1, "s", "Time step of the roll-out", gt=0)
    margin: float = param(0.03, "m", "Clearance the shield keeps beyond the footprint", ge=0)
    samples_v: int = param(9, "1", "Linear speeds of the fallback grid", ge=2)
    samples_omega: int = param(9, "1", "Turn rates of the fallback grid", ge=2)
    reverse_speed: float = param(0.2, "m/s", "Fastest reverse the fallback grid offers", ge=0)
    keep_direction: bool = param(
        False, "1", "Fall back on a command travelling the wanted way when one is safe"
    )


@pdataclass(frozen=True, config=STRICT)
class Motion:
    """The robot's command limits and outline, as the planners that roll out commands
    (the shield, DWA) need them. No field has a default: they come from a robot spec
    (``RobotSpec.motion`` in :mod:`iapf.world.robot`), the one place limits live."""

    footprint: float = param(..., "m", "Radius of the robot's bounding circle", gt=0)
    v_max: float = param(..., "m/s", "Fastest forward speed", gt=0)
    omega_max: float = param(..., "rad/s", "Turn-rate limit", gt=0)
    a_max: float = param(..., "m/s^2", "Linear acceleration limit", gt=0)
    alpha_max: float = param(..., "rad/s^2", "Angular acceleration limit", gt=0)
    rim_speed: float = param(..., "m/s", "Wheel rim speed limit (speed x wheel radius)", gt=0)
    half_track: float = param(
        ..., "m", "Half the wheel separation the wheels are commanded with", gt=0
    )
    half_length: float = param(
        0.0, "m", "Half length of a box footprint (0: the footprint is the circle)", ge=0
    )
    half_width: float = param(
        0.0, "m", "Half width of a box footprint (0: the footprint is the circle)", ge=0
    )

    @property
    def box(self) -> Footprint | None:
        """The box footprint, or None when the footprint is the circle."""
        if self.half_length <= 0.0:
            return None
        return Footprint(self.footprint, self.half_length, self.half_width)


def rollout_clearance(
    pose: Pose,
    v: FloatArray,
    omega: FloatArray,
    obstacles: FloatArray,
    motion: Motion,
    params: ShieldParams,
) -> FloatArray:
    """Smallest clearance [m] over the roll-out of each candidate command.

    Parameters
    ----------
    pose
        The robot now, with the command applied last (``pose.v``, ``pose.omega``).
    v, omega
        Candidate commands [m/s], [rad/s], shape (N,).
    obstacles
        Rows ``[x, y, vx, vy, r + footprint]`` now [m, m/s], shape (K, 5), as
        :meth:`Shield.near` gives them (``r`` alone for a box footprint).

    Returns
    -------
    ndarray, shape (N,)
        Minimum over the roll-out's samples (after the first step) of the distance
        from the robot's centre to any obstacle surface minus the footprint [m].
    """
    n_steps = max(1, math.ceil(params.horizon / params.step))
    dt = params.horizon / n_steps
    x = np.full(v.shape, pose.x)
    y = np.full(v.shape, pose.y)
    th = np.full(v.shape, pose.theta)
    cv = np.full(v.shape, pose.v)
    cw = np.full(v.shape, pose.omega)
    c, vel, r = obstacles[:, 0:2], obstacles[:, 2:4], obstacles[:, 4]
    box = motion.box
    worst = np.full(v.shape, np.inf)
    poses: list[tuple[FloatArray, FloatArray, FloatArray]] = []
    dv, dw = motion.a_max * dt, motion.alpha_max * dt
    for i in range(1, n_steps + 1):
        # np.clip's own arithmetic, without its per-call cost
        cv = cv + np.minimum(np.maximum(v - cv, -dv), dv)
        cw = cw + np.minimum(np.maximum(omega - cw, -dw), dw)
        th = th + cw * dt
        x = x + cv * np.cos(th) * dt
        y = y + cv * np.sin(th) * dt
        if box is not None:  # all the samples' gaps at once, below
            poses.append((x, y, th))
            continue
        ox = c[:, 0] + vel[:, 0] * (i * dt)  # (K,)
        oy = c[:, 1] + vel[:, 1] * (i * dt)
        gap = np.hypot(x[:, None] - ox[None, :], y[:, None] - oy[None, :]) - r[None, :]
        worst = np.minimum(worst, gap.min(axis=1))
    if box is None:
        return worst
    # One call for the roll-out's samples (S, N) and the obstacles where each sample
    # has them, (S, 1, K, 2): the same gaps as sample by sample, at a sixth of the calls.
    xs, ys, ths = (np.stack(a) for a in zip(*poses, strict=True))
    at = np.arange(1, n_steps + 1, dtype=float)[:, None, None] * dt
    gap = box.gaps(xs, ys, ths, (c[None, :, :] + vel[None, :, :] * at)[:, None], r)  # (S, N, K)
    least: FloatArray = np.minimum(worst, gap.min(axis=(0, 2)))
    return least


class Shield:
    """The shield of one run (module docstring); it keeps the obstacles as arrays
    while they stay as they are, so a still scene converts them once."""

    def __init__(self, motion: Motion, params: ShieldParams | None = None) -> None:
        self.motion = motion
        self.params = params or ShieldParams()
        self._grid = _grid(motion, self.params)
        self._key: object = None
        self._arrays: tuple[FloatArray, FloatArray, FloatArray] | None = None
        self._gaps_key: object = None
        self._gaps: FloatArray | None = None
        self._arrays_of_gaps: FloatArray | None = None

    def arrays(self, obstacles: ObstacleView) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Centres (K, 2), velocities (K, 2) and radii (K,) of ``obstacles`` [m, m/s]."""
        key = (obstacles.centres, obstacles.radii, obstacles.velocities)
        if self._arrays is None or key != self._key:
            self._arrays = (
                np.asarray(obstacles.centres, dtype=float).reshape(-1, 2),
                np.asarray(obstacles.velocities, dtype=float).reshape(-1, 2),
                np.asarray(obstacles.radii, dtype=float),
            )
            self._key = key
        return self._arrays

    def box_gaps(self, pose: Pose, obstacles: ObstacleView) -> FloatArray:
        """Gap [m] from the box footprint at ``pose`` to each obstacle now (the motion's
        box; :meth:`near` needs them, and so does a planner's clearance at the same pose:
        the last pose's are kept)."""
        box = self.motion.box
        if box is None:
            raise ValueError("box_gaps() of a shield whose footprint is a circle")
        c, _vel, r = self.arrays(obstacles)
        key = (pose.x, pose.y, pose.theta)
        if self._gaps is None or key != self._gaps_key or self._arrays_of_gaps is not c:
            self._gaps = box.gaps(pose.x, pose.y, pose.theta, c, r)
            self._gaps_key, self._arrays_of_gaps = key, c
        return self._gaps

    def near(
        self, pose: Pose, obstacles: ObstacleView, speed: float
    ) -> tuple[list[list[float]], float]:
        """Rows ``[x, y, vx, vy, r + footprint]`` of the obstacles a robot at most
        ``speed`` [m/s] fast can come within the margin of, and the clearance now [m]."""
        m, p = self.motion, self.params
        box = m.box
        if box is not None:  # the box's own gap; rows carry the bare radius
            c, vel, r = self.arrays(obstacles)
            gaps = self.box_gaps(pose, obstacles)
            near = gaps <= (speed + np.hypot(vel[:, 0], vel[:, 1])) * p.horizon + p.margin
            return np.column_stack((c[near], vel[near], r[near])).tolist(), float(gaps.min())
        if obstacles.size <= SCAN_UP_TO:  # plain floats: NumPy's call cost would dominate
            rows, nearest = [], math.inf
            for (cx, cy), radius, (vx, vy) in zip(*obstacles, strict=True):
                gap = math.hypot(cx - pose.x, cy - pose.y) - radius - m.footprint
                nearest = min(nearest, gap)
                if gap <= (speed + math.hypot(vx, vy)) * p.horizon + p.margin:
                    rows.append([cx, cy, vx, vy, radius + m.footprint])
            return rows, nearest
        c, vel, r = self.arrays(obstacles)
        gaps = np.hypot(c[:, 0] - pose.x, c[:, 1] - pose.y) - r - m.footprint
        near = gaps <= (speed + np.hypot(vel[:, 0], vel[:, 1])) * p.horizon + p.margin
        picked = np.column_stack((c[near], vel[near], r[near] + m.footprint)).tolist()
        return picked, float(gaps.min())

    def filter(self, pose: Pose, wanted: Command, obstacles: ObstacleView) -> Command:
        """The wanted command if it stays clear, else the nearest one that does."""
        if obstacles.size == 0:
            return wanted
        m, p = self.motion, self.params
        # Only what can come within the margin during the roll-out can matter: the
        # wanted command's roll-out never goes faster than max(|v now|, |v wanted|).
        fastest = max(abs(pose.v), abs(wanted.v))
        rows, nearest = self.near(pose, obstacles, fastest)
        if not rows:
            return wanted  # nothing can come within the margin
        floor = min(p.margin, nearest - 1e-3)
        if rollout_one(pose, wanted, rows, m, p) >= floor:
            return wanted
        # What any candidate can reach (a superset of ``rows``).
        reachable, _ = self.near(pose, obstacles, max(m.v_max, fastest))
        v, w = self._grid
        worst = rollout_clearance(pose, v, w, np.asarray(reachable, dtype=float), m, p)
        safe = worst >= floor
        if not safe.any():
            k = int(np.argmax(worst))
            return Command(float(v[k]), float(w[k]))
        if p.keep_direction:
            onward = safe & (v * wanted.v > 0.0)
            if onward.any():
                safe = onward
        away = np.hypot((v - wanted.v) / m.v_max, (w - wanted.omega) / m.omega_max)
        k = int(np.argmin(np.where(safe, away, np.inf)))
        return Command(float(v[k]), float(w[k]))


def rollout_one(
    pose: Pose,
    command: Command,
    obstacles: list[list[float]],
    motion: Motion,
    params: ShieldParams,
) -> float:
    """:func:`rollout_clearance` of one command, on Python floats (the usual case:
    NumPy's per-call cost would exceed the arithmetic on a handful of obstacles).

    ``obstacles`` are rows ``[x, y, vx, vy, r + footprint]`` [m, m/s] (``r`` alone for
    a box footprint, whose gap is measured by :mod:`iapf.core.footprint`).
    """
    if motion.box is not None:
        rows = np.asarray(obstacles, dtype=float).reshape(-1, 5)
        one = (np.array([command.v]), np.array([command.omega]))
        return float(rollout_clearance(pose, *one, rows, motion, params)[0])
    n_steps = max(1, math.ceil(params.horizon / params.step))
    dt = params.horizon / n_steps
    x, y, th, cv, cw = pose.x, pose.y, pose.theta, pose.v, pose.omega
    dv, dw = motion.a_max * dt, motion.alpha_max * dt
    worst = math.inf
    for i in range(1, n_steps + 1):
        cv += min(dv, max(-dv, command.v - cv))
        cw += min(dw, max(-dw, command.omega - cw))
        th += cw * dt
        x += cv * math.cos(th) * dt
        y += cv * math.sin(th) * dt
        t = i * dt
        for ox, oy, vx, vy, reach in obstacles:
            gap = math.hypot(x - (ox + vx * t), y - (oy + vy * t)) - reach
            if gap < worst:
                worst = gap
    return worst


def _grid(motion: Motion, params: ShieldParams) -> tuple[FloatArray, FloatArray]:
    """The fallback commands: a grid over the velocity limits, within the wheel limit."""
    vs = np.linspace(-min(params.reverse_speed, motion.v_max), motion.v_max, params.samples_v)
    ws = np.linspace(-motion.omega_max, motion.omega_max, params.samples_omega)
    gv, gw = np.meshgrid(vs, ws, indexing="ij")
    vv, ww = gv.ravel(), gw.ravel()
    ok = np.abs(vv) + np.abs(ww) * motion.half_track <= motion.rim_speed + 1e-12
    return vv[ok], ww[ok]
