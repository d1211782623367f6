"""Reading the robot back from PyBullet once per control step: pose, contact, faults.

This is the closed loop's hot path, so every id, limit and constant is cached as a
plain attribute and each simulator query is made once: the base pose, the base
velocity and the wheel joint states, and contact points only with the obstacles
close enough to touch (:func:`touch_reach`). That is three or four PyBullet calls
and a few dozen float operations per control step.
"""

from __future__ import annotations

import math

import pybullet as p

from iapf.physics.frames import yaw_of
from iapf.physics.world import SCAN_UP_TO, World
from iapf.sim.plant import State
from iapf.sim.wheels import skid_slip
from iapf.world.robot import RobotSpec
from iapf.world.scenario import Scenario

#: Slack [m] added to :func:`touch_reach` for round-off in the pose and the obstacles'
#: positions.
TOUCH_SLACK = 0.02


def touch_reach(spec: RobotSpec, tip_angle: float) -> float:
    """Farthest any part of the robot reaches from the axle midpoint, seen from above [m].

    Upright, every part lies inside the footprint circle. Tilted by φ, a part at
    height z above or below the axle moves sideways by at most |z| sin φ; past
    ``tip_angle`` the run is a fault anyway. Plus :data:`TOUCH_SLACK`.
    """
    above = spec.ground_clearance + spec.body_height - spec.wheel_radius  # chassis top
    height = max(above, spec.wheel_radius)  # the wheels reach r above and below
    lean = height * math.sin(min(tip_angle, 0.5 * math.pi))
    return spec.footprint_radius + lean + TOUCH_SLACK


class Readback:
    """Samples :class:`~iapf.sim.plant.State` from a built world and tracks faults.

    Faults, in the order checked:

    - a non-finite pose (``non-finite state``);
    - tilt from upright past ``PhysicsParams.tip_angle`` (``tipped over``);
    - wheel slip past ``PhysicsParams.slip_threshold`` for ``slip_duration`` or
      longer (``wheel slip``). A short burst is normal: a command that reverses in
      one control step spins the wheels round faster than friction can stop the
      robot (about 0.2 s of slip up to 1.4 m/s, measured); sustained slip means the
      robot has lost traction.

    Parameters
    ----------
    world
        Ids of the built world.
    scenario
        Supplies the robot's wheel radius and track and the fault limits.
    """

    def __init__(self, world: World, scenario: Scenario) -> None:
        phys, spec = scenario.physics, scenario.robot
        self.client, self.robot, self.ground = world.client, world.robot, world.ground
        self.wheels = world.wheels
        self.com_offset = world.com_offset
        self.radius = spec.wheel_radius
        self.half_track = 0.5 * spec.track
        self.skid = spec.drive == "skid"
        self.tip_angle = phys.tip_angle
        self.cos_tip = math.cos(phys.tip_angle)
        self.slip_threshold = phys.slip_threshold
        self.slip_duration = phys.slip_duration
        self.slip_since: float | None = None
        self.peak_slip = 0.0
        self.peak_skid = 0.0
        self.wheel_speeds = (0.0, 0.0)
        self.wheel_angles = (0.0, 0.0)
        self.min_cos_tilt = 1.0
        self.motion = world.motion
        footprint = touch_reach(spec, phys.tip_angle)
        # (body id, squared reach [m^2]) of each obstacle, in scenario order: contacts
        # are queried only with obstacles whose centre is this close to the axle.
        self.touch_reach = tuple(
            (body, (footprint + obs.radius) ** 2)
            for body, obs in zip(world.obstacles, scenario.obstacles, strict=True)
        )
        self.scan = len(self.touch_reach) <= SCAN_UP_TO
        # Bound once: attribute lookups on the module cost as much as the arithmetic.
        self._pose = p.getBasePositionAndOrientation
        self._velocity = p.getBaseVelocity
        self._joints = p.getJointStates
        self._contacts = p.getContactPoints

    @property
    def peak_tilt(self) -> float:
        """Largest tilt from upright sampled so far [rad]."""
        return math.acos(max(-1.0, min(1.0, self.min_cos_tilt)))

    def sample(self, t: float, last: State) -> State:
        """The state at time ``t`` [s]; ``last`` supplies the pose if the new one is not finite."""
        client, robot = self.client, self.robot
        com, q = self._pose(robot, physicsClientId=client)
        qx, qy, qz, qw = q
        # PyBullet reports the centre of mass; the reference point is the axle midpoint.
        cx, cy, cz = self.com_offset
        x = com[0] - (
            (1.0 - 2.0 * (qy * qy + qz * qz)) * cx
            + 2.0 * (qx * qy - qw * qz) * cy
            + 2.0 * (qx * qz + qw * qy) * cz
        )
        y = com[1] - (
            2.0 * (qx * qy + qw * qz) * cx
            + (1.0 - 2.0 * (qx * qx + qz * qz)) * cy
            + 2.0 * (qy * qz - qw * qx) * cz
        )
        theta = yaw_of(q)
        if not math.isfinite(x + y + theta):  # NaN or inf anywhere in pose or quaternion
            return State(last.x, last.y, last.theta, t, fault=f"non-finite state at t = {t:.3f} s")
        contact = self._near_touching(x, y, t) if self.scan else self._touching()
        # The cheap comparisons stay inline (this runs every control step); the
        # messages are built only when a limit is crossed.
        cos_tilt = 1.0 - 2.0 * (qx * qx + qy * qy)
        if cos_tilt < self.min_cos_tilt:
            self.min_cos_tilt = cos_tilt
        if cos_tilt < self.cos_tip:
            return State(x, y, theta, t, contact, self._tipped_message(cos_tilt, t))
        return State(x, y, theta, t, contact, self._slipping(theta, t))

    def _near_touching(self, x: float, y: float, t: float) -> bool:
        """Any contact point (distance ≤ 0) with an obstacle close enough to touch at ``t``."""
        robot, client = self.robot, self.client
        for (body, reach), (cx, cy) in zip(
            self.touch_reach, self.motion.position_tuples(t), strict=True
        ):
            dx, dy = cx - x, cy - y
            if dx * dx + dy * dy > reach:
                continue
            for point in self._contacts(robot, body, physicsClientId=client):
                if point[8] <= 0.0:
                    return True
        return False

    def _touching(self) -> bool:
        """Any contact point (distance ≤ 0) between the robot and a body other than the ground."""
        robot, ground = self.robot, self.ground
        for point in self._contacts(robot, physicsClientId=self.client):
            other = point[2] if point[1] == robot else point[1]
            if other != ground and other != robot and point[8] <= 0.0:
                return True
        return False

    def _tipped_message(self, cos_tilt: float, t: float) -> str:
        # cos(tilt) = R_zz = 1 − 2 (qx² + qy²): the comparison needs no acos per step.
        tilt = math.acos(max(-1.0, cos_tilt))
        return (
            f"tipped over: tilt {tilt:.3f} rad > tip_angle {self.tip_angle:g} rad at t = {t:.3f} s"
        )

    def wheel_slip(self, theta: float) -> float:
        """Larger of the two wheels' slip [m/s]: rim speed minus ground speed along the heading
        (a skid base: :func:`iapf.sim.wheels.skid_slip`, its scrub left out).

        A wheel centre at lateral offset ``s`` from the centre of mass (left +) moves
        along the heading at ``v_fwd − ω_z s`` while the robot is upright. Also
        records the axle's sideways skid (:attr:`peak_skid`) and the wheel speeds.
        """
        client, robot = self.client, self.robot
        (vx, vy, _), (_, _, wz) = self._velocity(robot, physicsClientId=client)
        left, right = self._joints(robot, self.wheels, physicsClientId=client)
        cos_t, sin_t = math.cos(theta), math.sin(theta)
        forward = vx * cos_t + vy * sin_t
        cx, cy = self.com_offset[0], self.com_offset[1]
        # Sideways speed of the axle midpoint (-c from the centre of mass):
        # v_com,lat - ω_z c_x. Wheels that roll without skidding give none.
        skid = abs(-vx * sin_t + vy * cos_t - wz * cx)
        if skid > self.peak_skid:
            self.peak_skid = skid
        self.wheel_speeds = (left[1], right[1])
        self.wheel_angles = (left[0], right[0])
        if self.skid:
            return skid_slip(self.radius, left[1], right[1], forward)
        slip_left = abs(left[1] * self.radius - (forward - wz * (self.half_track - cy)))
        slip_right = abs(right[1] * self.radius - (forward + wz * (self.half_track + cy)))
        return float(max(slip_left, slip_right))

    def _slipping(self, theta: float, t: float) -> str | None:
        slip = self.wheel_slip(theta)
        if slip > self.peak_slip:
            self.peak_slip = slip
        if slip <= self.slip_threshold:
            self.slip_since = None
            return None
        if self.slip_since is None:
            self.slip_since = t
        lasted = t - self.slip_since
        if lasted + 1e-9 < self.slip_duration:
            return None
        return (
            f"wheel slip {slip:.3f} m/s past slip_threshold {self.slip_threshold:g} m/s "
            f"for {lasted:.2f} s (slip_duration {self.slip_duration:g} s) at t = {t:.3f} s"
        )
