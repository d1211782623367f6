"""``route-iapf`` and ``route-dwa``: a route over the known map (:mod:`iapf.planners.route.plan`)
followed by a local planner.

Both planners plan the route once, when built, from the scenario's obstacles at
t = 0 (the known map), and then, each control step:

1. **Progress.** The robot's position is projected on the route, searched from the
   progress so far to ``search_ahead`` past it, so the progress never runs back
   (a route that doubles back is not short-cut through a wall).
2. **Moving goal.** The local planner's goal is the route's point ``lookahead``
   further on; past the route's end it is the goal itself.
3. **Speed.** The route's speed profile at the progress (corners, braking at the
   robot's ``a_max``), and a clearance cap: when the gap between the robot's
   footprint (its box at its heading) and the nearest obstacle is ``slow_clearance``
   the robot is at ``slow_fraction`` of its top speed, rising linearly to the top
   speed at ``fast_clearance``. In a turn the speed is lowered so that the
   centripetal acceleration ``v |ω|`` stays within the robot's ``a_max``: the spec's
   limit is set by traction, and a skid-steer base that turns faster than that slips.

The followers:

``route-iapf``
    A potential field (the IAPF's two ingredients with sizes): unit attraction to the
    moving goal plus, from each obstacle whose surface is within ``influence`` of the
    robot's side (clearance beyond the half-width), a radial push
    ``repulsion · (influence/d - 1)``, capped at ``push_cap``. The force goes through
    the polar law (Eq. 11-14, the scenario's speed law, ``ρ`` measured to the real
    goal), then the speed caps, then the collision shield (:mod:`iapf.core.shield`),
    which rolls out the footprint itself (the box, at each heading) and, when it
    overrides the command, keeps its direction of travel if it can
    (``keep_direction``): the moving goal lies ahead on the route, so a robot sent
    backwards would only be led forward into the same override again. The roll-out
    is sampled every control period (``shield_step``): at 4 rad/s a box corner
    0.33 m out sweeps 13 cm in the still scenes' 0.1 s step, about the diameter of a
    BARN cylinder, so a contact between two samples went unseen.
``route-dwa``
    The dynamic window approach (:mod:`iapf.planners.dwa`, the footprint checked at each
    arc pose) with the moving goal as its heading target, the real goal's distance
    for its final slow-down, and the speed caps applied to the velocity it chooses.

Both take the robot's width, not its circumscribed circle, as the size that must
pass between obstacles (the route keeps them centred in gaps): the half-width is
:func:`half_width`, the inscribed radius of the robot spec's footprint (0.215 m for
the Jackal's 0.508 x 0.430 m box, against 0.333 m for its bounding circle).
"""

from __future__ import annotations

import math
from typing import ClassVar

import numpy as np
from pydantic.dataclasses import dataclass as pdataclass

from iapf.core.control import Command, ControllerParams, polar_law
from iapf.core.declare import Offers, PlannerContext, PlannerDeclaration, RobotView
from iapf.core.footprint import Footprint
from iapf.core.params import STRICT, param
from iapf.core.planning import ObstacleView, Output, Pose
from iapf.core.shield import Motion, Shield, ShieldParams
from iapf.planners.dwa import DwaParams, DwaPlanner
from iapf.planners.route.plan import Route, RouteParams, plan_route


@pdataclass(frozen=True, config=STRICT)
class FollowParams:
    """Parameters shared by the route followers (chosen once on BARN's even worlds)."""

    lookahead: float = param(0.8, "m", "Moving goal: this far along the route past the robot", gt=0)
    search_ahead: float = param(1.5, "m", "Progress is searched this far past itself", gt=0)
    slow_clearance: float = param(
        0.02, "m", "Footprint-to-obstacle gap at which the speed is slow_fraction", ge=0
    )
    fast_clearance: float = param(
        1.0, "m", "Footprint-to-obstacle gap from which the top speed is allowed", gt=0
    )
    slow_fraction: float = param(0.1, "1", "Speed at slow_clearance, fraction of top speed", gt=0)
    heading_gain: float = param(10.0, "1/s", "k_α of the polar law while following", gt=0)
    shield_horizon: float = param(
        0.6, "s", "Roll-out of route-iapf's shield (shorter than the still scenes' 1.5 s)", gt=0
    )
    shield_step: float = param(
        0.05,
        "s",
        "Sample step of route-iapf's shield roll-out: BARN's control period (20 Hz), so the "
        "first sample is the pose at the next command",
        gt=0,
    )
    dwa_horizon: float = param(0.8, "s", "route-dwa's heading prediction (the aim is near)", gt=0)


@pdataclass(frozen=True, config=STRICT)
class RouteFieldParams:
    """Parameters of ``route-iapf``'s field."""

    influence: float = param(
        0.15, "m", "Obstacles push within this clearance (beyond the half-width)", gt=0
    )
    repulsion: float = param(0.3, "1", "Push relative to the unit attraction", ge=0)
    push_cap: float = param(3.0, "1", "Cap of one obstacle's push", gt=0)


#: How much wider [m] than ``influence`` route-iapf's NumPy pre-selection of the pushing
#: obstacles is (NumPy's and Python's ``hypot`` may differ in the last bit).
_NEAR_SLACK = 1e-9


def half_width(robot: RobotView) -> float:
    """Half the robot's width [m]: the radius of the largest circle inside its footprint
    (half the box's width, or the circle's radius)."""
    return float(robot.footprint.inscribed)


def top_speed(context: PlannerContext[FollowParams]) -> float:
    """Fastest forward speed [m/s]: the controller's, the spec's and the wheels' limits
    (``RobotSpec.motion``)."""
    return float(_motion(context).v_max)


class RouteTracker:
    """The route, the progress along it and the speed caps (steps 1-3 of the module
    docstring); one per run."""

    def __init__(
        self,
        route: Route,
        half_width: float,
        v_max: float,
        a_max: float,
        params: FollowParams,
        footprint: Footprint,
    ) -> None:
        self.route = route
        self.footprint = footprint
        self.params = params
        self.half_width = half_width
        self.v_max = v_max
        self.a_max = a_max
        self.progress = 0.0

    def advance(self, x: float, y: float) -> tuple[float, float]:
        """Update the progress for the robot at (x, y) [m]; the moving goal [m]."""
        p = self.params
        s = self.route.project(x, y, self.progress, self.progress + p.search_ahead)
        self.progress = max(self.progress, s)
        return self.route.at(self.progress + p.lookahead)

    def clearance(self, x: float, y: float, theta: float, obstacles: ObstacleView) -> float:
        """Gap [m] between the robot's footprint (its box, at its heading) and the
        nearest obstacle."""
        if obstacles.size == 0:
            return math.inf
        return float(np.min(self.footprint.gaps(x, y, theta, obstacles.centres, obstacles.radii)))

    def affected_by(self, centres: np.ndarray, radii: np.ndarray) -> bool:
        """Whether these discs could change the route ahead of the progress
        (:meth:`Route.affected_by`)."""
        return self.route.affected_by(centres, radii, self.progress)

    def lateral_cap(self, v: float, omega: float) -> float:
        """``v`` [m/s] lowered so the turn's centripetal acceleration ``v |ω|`` stays
        within the robot's ``a_max`` (the spec's traction-bound limit)."""
        turn = abs(omega)
        return v if v * turn <= self.a_max else self.a_max / turn

    def speed_cap(self, clear: float) -> float:
        """Speed allowed at the progress and this side clearance [m/s]."""
        p = self.params
        along = self.route.speed_at(self.progress, self.v_max, self.a_max)
        span = max(p.fast_clearance - p.slow_clearance, 1e-9)
        u = min(max((clear - p.slow_clearance) / span, 0.0), 1.0)
        near = self.v_max * (p.slow_fraction + (1.0 - p.slow_fraction) * u)
        return min(along, near)


def _tracker(context: PlannerContext[FollowParams], route_params: RouteParams) -> RouteTracker:
    """Plan the route of the run (its obstacles at t = 0) and track it."""
    robot, params = context.robot, context.params
    centres = np.array(context.obstacles.centres, dtype=float).reshape(-1, 2)
    radii = np.array(context.obstacles.radii, dtype=float)
    width = half_width(robot)
    v_max = top_speed(context)
    start = context.start[:2]
    goal = context.goal
    route = plan_route(start, goal, centres, radii, width, v_max, route_params)
    return RouteTracker(route, width, v_max, robot.a_max, params, robot.footprint)


def _follow_controller(context: PlannerContext[FollowParams]) -> ControllerParams:
    ctrl, params = context.controller, context.params
    return ControllerParams(
        k_rho=ctrl.k_rho,
        k_alpha=params.heading_gain,
        v_max=top_speed(context),
        omega_max=min(ctrl.omega_max, context.robot.omega_max),
        goal_tolerance=ctrl.goal_tolerance,
        law=ctrl.law,
    )


class RouteIapfPlanner:
    """``route-iapf`` (module docstring); one instance per run."""

    name = "route-iapf"
    output: ClassVar[Output] = "command"

    def __init__(
        self,
        tracker: RouteTracker,
        controller: ControllerParams,
        shield: Shield,
        params: RouteFieldParams | None = None,
    ) -> None:
        self.tracker = tracker
        self.controller = controller
        self.shield = shield
        self.params = params or RouteFieldParams()

    def field(
        self, x: float, y: float, aim: tuple[float, float], obstacles: ObstacleView
    ) -> tuple[float, float]:
        """Unit attraction to ``aim`` plus the pushes of the obstacles within influence."""
        p = self.params
        ax, ay = aim[0] - x, aim[1] - y
        dist = max(math.hypot(ax, ay), 1e-9)
        fx, fy = ax / dist, ay / dist
        reach = p.influence
        w = self.tracker.half_width
        if obstacles.size == 0:
            return fx, fy
        # Only an obstacle whose surface is within reach pushes: NumPy finds them (a hair
        # wide of the test below, for round-off), and they are summed in scenario order,
        # as over all of them.
        c, _vel, radii = self.shield.arrays(obstacles)
        gap = np.hypot(c[:, 0] - x, c[:, 1] - y) - radii - w
        centres, all_radii = obstacles.centres, obstacles.radii
        for k in np.flatnonzero(gap < reach + _NEAR_SLACK).tolist():
            (cx, cy), r = centres[k], all_radii[k]
            dx, dy = x - cx, y - cy
            centre = math.hypot(dx, dy)
            d = centre - r - w
            if d >= reach or centre <= 1e-9:
                continue
            push = p.repulsion * min(reach / max(d, 1e-6) - 1.0, p.push_cap)
            fx += push * dx / centre
            fy += push * dy / centre
        return fx, fy

    def command(self, pose: Pose, goal: tuple[float, float], obstacles: ObstacleView) -> Command:
        """Polar law on the field toward the moving goal, speed caps, then the shield."""
        x, y = pose.x, pose.y
        aim = self.tracker.advance(x, y)
        fx, fy = self.field(x, y, aim, obstacles)
        v, omega = polar_law(x, y, pose.theta, fx, fy, goal, self.controller)
        if self.shield.motion.box is not None and obstacles.size:  # the shield's gaps, kept
            clear = float(np.min(self.shield.box_gaps(pose, obstacles)))
        else:
            clear = self.tracker.clearance(x, y, pose.theta, obstacles)
        v = min(v, self.tracker.speed_cap(clear))
        v = self.tracker.lateral_cap(v, omega)
        return self.shield.filter(pose, Command(v, omega), obstacles)

    def affected_by(self, centres: np.ndarray, radii: np.ndarray) -> bool:
        """Whether obstacles found since it was built (discs) could change its route."""
        return self.tracker.affected_by(centres, radii)


class RouteDwaPlanner:
    """``route-dwa`` (module docstring); one instance per run."""

    name = "route-dwa"
    output: ClassVar[Output] = "command"

    def __init__(self, tracker: RouteTracker, dwa: DwaPlanner) -> None:
        self.tracker = tracker
        self.dwa = dwa
        self._held = Command(0.0, 0.0)
        self._next = 0.0

    def command(self, pose: Pose, goal: tuple[float, float], obstacles: ObstacleView) -> Command:
        """DWA toward the moving goal every replanning period, with the speed caps."""
        aim = self.tracker.advance(pose.x, pose.y)
        if pose.t + 1e-9 < self._next:
            return self._held
        self._next = pose.t + self.dwa.params.replan
        rho = math.hypot(goal[0] - pose.x, goal[1] - pose.y)
        chosen = self.dwa.choose(pose, aim, obstacles, rho=rho)
        cap = self.tracker.speed_cap(self.tracker.clearance(pose.x, pose.y, pose.theta, obstacles))
        v = self.tracker.lateral_cap(min(chosen.v, cap), chosen.omega)
        self._held = Command(v, chosen.omega)
        return self._held

    def affected_by(self, centres: np.ndarray, radii: np.ndarray) -> bool:
        """Whether obstacles found since it was built (discs) could change its route."""
        return self.tracker.affected_by(centres, radii)


def _motion(context: PlannerContext[FollowParams]) -> Motion:
    """The limits of the robot spec: the shield rolls out the robot's footprint (its
    box, if it has one)."""
    return context.robot.motion(context.controller)


def make_iapf(context: PlannerContext[FollowParams]) -> RouteIapfPlanner:
    """Factory: ``route-iapf``, a route over the known map (Dijkstra on a grid
    inflated by the robot's half-width, shortcut) followed by a size-aware potential
    field with a lookahead point of the route as its moving goal, and a collision shield."""
    params = context.params
    tracker = _tracker(context, RouteParams())
    shield_params = ShieldParams(
        horizon=params.shield_horizon,
        step=params.shield_step,
        keep_direction=True,
    )
    shield = Shield(_motion(context), shield_params)
    return RouteIapfPlanner(tracker, _follow_controller(context), shield)


def make_dwa(context: PlannerContext[FollowParams]) -> RouteDwaPlanner:
    """Factory: ``route-dwa``, the same route followed by the dynamic window approach
    aiming at a lookahead point of the route."""
    params = context.params
    tracker = _tracker(context, RouteParams())
    dwa = DwaPlanner(
        _motion(context),
        _follow_controller(context),
        DwaParams(safety=0.02, horizon=params.dwa_horizon),
        circle=tracker.half_width,
    )
    return RouteDwaPlanner(tracker, dwa)


#: The route followers plan over the obstacles they are built with: a map.
_ROUTE_OFFERS = Offers(sizes=True, needs_map=True)

ROUTE_IAPF: PlannerDeclaration[FollowParams] = PlannerDeclaration(
    "route-iapf",
    make_iapf,
    FollowParams,
    "command",
    _ROUTE_OFFERS,
    "A route over the known map followed by a size-aware field and a collision shield.",
)
ROUTE_DWA: PlannerDeclaration[FollowParams] = PlannerDeclaration(
    "route-dwa",
    make_dwa,
    FollowParams,
    "command",
    _ROUTE_OFFERS,
    "The same route followed by the dynamic window approach.",
)
