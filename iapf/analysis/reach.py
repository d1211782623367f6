"""Where a planner's field can hold a minimum: the margin of ``iapf field``'s map."""

from __future__ import annotations

import math
from typing import Any

from iapf.core.planners import TapfParams
from iapf.world.scenario import Scenario

#: A Gompertz switch below this is taken as off when bounding where minima can be.
SWITCH_OFF = 1e-9
#: Margin [m] for a field whose reach cannot be read from its parameters (a plug-in's
#: declares a field but no influence radius ``r``): the paper's influence radius, TAPF's
#: default ``r`` (:class:`iapf.core.planners.TapfParams`).
UNKNOWN_REACH: float = TapfParams().r


def field_reach(planner: Any, scenario: Scenario) -> float:
    """How far past an obstacle's surface the planner's field can hold a minimum [m].

    A minimum needs a repulsive term to balance the attraction, so it lies within some
    obstacle's (or virtual obstacle's) reach: TAPF's influence radius ``r`` (Eq. 2);
    for IAPF the distance where the widest switch (ψ's, at ``psi_reach`` times the
    cone's radius; a virtual obstacle's radius ``virtual_reach·D/2 + r``, D up to
    ``pair_reach·2r``) falls below :data:`SWITCH_OFF`; for any other field,
    :data:`UNKNOWN_REACH`. The box of start, goal and
    obstacles grown by this covers every minimum, the goal's included.
    """
    p = getattr(planner, "params", None)
    if not hasattr(p, "r"):  # a field that names no influence radius (a plug-in's)
        return UNKNOWN_REACH
    assert p is not None
    sizes = max((o.radius for o in scenario.obstacles), default=0.0)
    sizes += scenario.robot.footprint_radius if getattr(p, "obstacle_size", False) else 0.0
    if not hasattr(p, "psi_reach"):  # TAPF
        return float(p.r) + (sizes if getattr(p, "obstacle_size", False) else 0.0)
    edge = p.r + (sizes if p.obstacle_size else 0.0)
    pair = 2.0 * p.r * max(p.pair_reach, 1.0)
    virtual = 0.5 * pair * p.virtual_reach + p.r  # about the pair midpoint, inside the box
    widest = max(edge, virtual) * max(1.0, p.psi_reach)
    reach = widest + math.log(-math.log(SWITCH_OFF)) / (0.1 * p.eta)
    # The printed ψ is not gated: far from every cone it can still balance the
    # attraction, but only where ξ S_rg <= 0.25·√2 per obstacle, i.e. near the goal.
    near_goal = 0.25 * math.sqrt(2.0) * len(scenario.obstacles) / p.xi
    return float(max(reach, near_goal))
