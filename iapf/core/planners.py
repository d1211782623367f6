"""TAPF and IAPF planners: the force the robot follows (paper Eq. 1-9).

Three planners share one interface:

- ``tapf``: Khatib's traditional APF (Eq. 1-3), the baseline.
- ``iapf``: the improved APF, working variant. It departs from the print in three
  places (see ``docs/interpretation.md``); the first two are needed for the goal to
  be reached at all, the third for EN3/EN6 to survive small perturbations:

  1. ``psi`` (Eq. 5) is gated by a Gompertz switch of the obstacle (edge at
     ``psi_reach`` times the cone's radius, so the turn starts before the robot
     meets the cone) and multiplied by the goal factor ``S_rg^n``, like the cone
     it accompanies. As printed it is global and ungated, and still pushes ~0.25
     at the goal, so the goal is not an equilibrium.
  2. The virtual obstacle of Eq. 6-7 uses the true distance ``S_aor = ||q_ao - q||``
     and an influence radius ``virtual_reach * D/2 + r`` (it stands for the pair
     and the gap between them), instead of ``||q_ao - q|| / (2r)`` gated at ``r``,
     whose cone outweighs the attraction over several metres.
  3. A pair makes a virtual obstacle when ``D <= pair_reach * 2r`` (1.2), not only
     ``D <= 2r``: the paper's SSOD pairs sit exactly at ``D = 2r``, and a few
     centimetres more leave a gap the cones still close.

- ``iapf-literal``: Eq. 4-8 exactly as printed, kept so reports show both.

All three are force planners of the contract in :mod:`iapf.core.planning`
(``output = "force"``): the loop calls :meth:`force` with an
:class:`~iapf.core.planning.ObstacleView`, of which these fields use the centres only
(the paper's fields know no obstacle size; its influence radius ``r`` is a
parameter). The field itself evaluates on Python floats (one robot,
:meth:`force_at`) or on NumPy arrays (field maps and batches, :meth:`evaluate`,
:meth:`force_array`) with the same code. Each is declared at the end of this module
(:data:`TAPF`, :data:`IAPF`, :data:`IAPF_LITERAL`); the registry builds them by name
(:mod:`iapf.sim.registry`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, ClassVar, Literal, Protocol

import numpy as np
from numpy.typing import NDArray
from pydantic.dataclasses import dataclass as pdataclass

from iapf.core import fastpath, fields
from iapf.core.declare import Offers, PlannerContext, PlannerDeclaration, Style
from iapf.core.fields import Num, Term
from iapf.core.numerics import ARRAY, SCALAR, Ops
from iapf.core.params import STRICT, param
from iapf.core.planning import ObstacleView, Output
from iapf.core.spatial import IndexCache

Point = tuple[Num, Num]


@pdataclass(frozen=True, config=STRICT)
class TapfParams:
    """Parameters of the traditional APF (Eq. 1-2)."""

    xi: float = param(2.25, "1/m^2", "Attractive gain ξ", gt=0)
    eta: float = param(2000.0, "m^2", "Repulsive gain η", gt=0)
    r: float = param(2.0, "m", "Influence radius r of each obstacle", gt=0)
    s_floor: float = param(1e-3, "m", "Distance floor keeping 1/S_or finite", gt=0)
    obstacle_size: bool = param(
        False, "1", "Measure S_or from obstacle surfaces + footprint (paper: from centres)"
    )


#: Largest exponent ``n`` of the goal factor S_rg^n (the paper uses 2; far beyond it the
#: factor underflows to zero everywhere but at the goal). Listed in :mod:`iapf.world.caps`.
MAX_GOAL_EXPONENT = 100.0


@pdataclass(frozen=True, config=STRICT)
class IapfParams:
    """Parameters of the improved APF (Eq. 4-8)."""

    xi: float = param(2.25, "1/m^2", "Attractive gain ξ", gt=0)
    eta_per_xi: float = param(10.0, "1", "η/ξ; the paper sets η = 10ξ", gt=0)
    r: float = param(1.5, "m", "Influence radius r: the Gompertz switch's edge", gt=0)
    n: float = param(
        1.9, "1", "Exponent n of the GNRON goal factor S_rg^n", ge=1, le=MAX_GOAL_EXPONENT
    )
    psi_reach: float = param(
        1.25, "1", "Working variant: ψ is gated at this multiple of the cone's radius", gt=0
    )
    virtual_reach: float = param(
        1.15, "1", "Working variant: virtual obstacle radius = virtual_reach·D/2 + r", gt=0
    )
    pair_reach: float = param(
        1.2, "1", "Working variant: a pair makes a virtual obstacle when D <= pair_reach·2r", gt=0
    )
    obstacle_size: bool = param(
        False, "1", "Move each cone's edge out by obstacle radius + footprint (paper: centres)"
    )

    @property
    def eta(self) -> float:
        """Repulsive gain η, the cone's height [m]."""
        return self.eta_per_xi * self.xi


@dataclass(frozen=True, slots=True)
class FieldSample:
    """A planner's field at N query points.

    Attributes
    ----------
    potential
        ``U(q)``, shape (N,).
    force
        ``-grad U(q)`` (Eq. 9), shape (N, 2).
    """

    potential: NDArray[np.float64]
    force: NDArray[np.float64]


class FieldPlanner(Protocol):
    """A potential-field planner: the contract's ``force`` and the field behind it."""

    name: str
    output: ClassVar[Output]

    def term(self, q: Point, goal: Point, obstacles: Sequence[Point], ops: Ops) -> Term:
        """Total potential and gradient at ``q`` given obstacle centres at this instant."""
        ...

    def force(
        self, x: float, y: float, goal: tuple[float, float], obstacles: ObstacleView
    ) -> tuple[float, float]:
        """Force (F_x, F_y) of Eq. 9 at one point, on Python floats (the loop's call)."""
        ...

    def force_at(
        self, x: float, y: float, goal: tuple[float, float], obstacles: Sequence[Point]
    ) -> tuple[float, float]:
        """Force (F_x, F_y) of Eq. 9 at one point for obstacle centres ``obstacles`` [m]."""
        ...


class _PlannerBase:
    name: str = ""
    output: ClassVar[Output] = "force"

    def term(self, q: Point, goal: Point, obstacles: Sequence[Point], ops: Ops) -> Term:
        raise NotImplementedError

    def force(
        self, x: float, y: float, goal: tuple[float, float], obstacles: ObstacleView
    ) -> tuple[float, float]:
        """The contract's force (:class:`iapf.core.planning.ForcePlanner`); centres only."""
        return self.force_at(x, y, goal, obstacles.centres)

    def force_at(
        self, x: float, y: float, goal: tuple[float, float], obstacles: Sequence[Point]
    ) -> tuple[float, float]:
        """Force (F_x, F_y) of Eq. 9 at ``(x, y)`` [m] for obstacle centres [m]."""
        t = self.term((x, y), goal, obstacles, SCALAR)
        return -t.dx, -t.dy

    def force_array(
        self, qx: Any, qy: Any, goal: tuple[Any, Any], obstacles: Sequence[Point]
    ) -> tuple[Any, Any]:
        """Force (F_x, F_y) at many points at once: arrays broadcast with each other."""
        t = self.term((qx, qy), goal, obstacles, ARRAY)
        return -t.dx, -t.dy

    def evaluate(
        self,
        points: NDArray[np.float64],
        goal: tuple[float, float],
        obstacles: Sequence[tuple[float, float]],
    ) -> FieldSample:
        """Potential and force at ``points`` (N, 2) [m] for fixed obstacle centres."""
        pts = np.asarray(points, dtype=float)
        t = self.term((pts[:, 0], pts[:, 1]), goal, obstacles, ARRAY)
        u = np.broadcast_to(t.u, pts.shape[:1]).astype(float)
        force = np.stack([-np.broadcast_to(t.dx, u.shape), -np.broadcast_to(t.dy, u.shape)], -1)
        return FieldSample(u, force)


class TapfPlanner(_PlannerBase):
    """Khatib's traditional artificial potential field (Eq. 1-3)."""

    name = "tapf"

    def __init__(self, params: TapfParams | None = None, sizes: Sequence[float] = ()) -> None:
        self.params = params or TapfParams()
        # Obstacle radius + footprint per obstacle [m], used when params.obstacle_size.
        self.sizes = tuple(sizes) if self.params.obstacle_size else ()

    def term(self, q: Point, goal: Point, obstacles: Sequence[Point], ops: Ops) -> Term:
        p = self.params
        total = fields.attractive(fields.offset(q[0], q[1], goal[0], goal[1], ops), p.xi)
        for k, (ox, oy) in enumerate(obstacles):
            obs = fields.offset(q[0], q[1], ox, oy, ops)
            if self.sizes:
                obs = fields.Offset(obs.dx, obs.dy, obs.s - self.sizes[k], obs.ux, obs.uy)
            total = total + fields.tapf_repulsive(obs, p.eta, p.r, ops, p.s_floor)
        return total


class IapfPlanner(_PlannerBase):
    """The improved artificial potential field (Eq. 4-8).

    Parameters
    ----------
    params
        Gains and radii.
    variant
        ``"working"`` (the default, ``iapf``) or ``"literal"`` (``iapf-literal``).
    """

    def __init__(
        self,
        params: IapfParams | None = None,
        variant: Literal["working", "literal"] = "working",
        sizes: Sequence[float] = (),
    ) -> None:
        self.params = params or IapfParams()
        self.variant = variant
        # Obstacle radius + footprint per obstacle [m], used when params.obstacle_size.
        self.sizes = tuple(sizes) if self.params.obstacle_size else ()
        self.name = "iapf" if variant == "working" else "iapf-literal"
        self._index = IndexCache()  # the many-obstacle kernel's index, kept for this run

    def force(
        self, x: float, y: float, goal: tuple[float, float], obstacles: ObstacleView
    ) -> tuple[float, float]:
        """The contract's force; the working variant goes straight to the fused kernel."""
        if self.variant == "literal" or self.sizes:
            return super().force_at(x, y, goal, obstacles.centres)
        return fastpath.iapf_force(x, y, goal, obstacles.centres, self.params, cache=self._index)

    def force_at(
        self, x: float, y: float, goal: tuple[float, float], obstacles: Sequence[Point]
    ) -> tuple[float, float]:
        if self.variant == "literal" or self.sizes:
            return super().force_at(x, y, goal, obstacles)
        # The fused kernel computes the same numbers as term() (tests/test_fastpath.py).
        return fastpath.iapf_force(x, y, goal, obstacles, self.params, cache=self._index)

    def force_array(
        self, qx: Any, qy: Any, goal: tuple[Any, Any], obstacles: Sequence[Point]
    ) -> tuple[Any, Any]:
        if self.variant == "literal" or self.sizes:
            return super().force_array(qx, qy, goal, obstacles)
        return fastpath.iapf_force(qx, qy, goal, obstacles, self.params, ARRAY)

    def term(self, q: Point, goal: Point, obstacles: Sequence[Point], ops: Ops) -> Term:
        p = self.params
        to_goal = fields.offset(q[0], q[1], goal[0], goal[1], ops)
        total = fields.attractive(to_goal, p.xi)
        factor = fields.goal_factor(to_goal, p.n, ops)
        literal = self.variant == "literal"
        for k, (ox, oy) in enumerate(obstacles):
            edge = p.r + self.sizes[k] if self.sizes else p.r
            total = total + self._obstacle(q, (ox, oy), factor, 1.0, edge, ops, gated=not literal)
        for i in range(len(obstacles)):
            for j in range(i + 1, len(obstacles)):
                total = total + self._virtual(q, obstacles[i], obstacles[j], factor, ops)
        return total

    def _obstacle(
        self,
        q: Point,
        centre: Point,
        factor: Term,
        scale: float,
        radius: Any,
        ops: Ops,
        *,
        gated: bool,
    ) -> Term:
        """One (real or virtual) obstacle's cone and ``psi`` (Eq. 4-5, Eq. 7)."""
        eta = self.params.eta
        obs = fields.offset(q[0], q[1], centre[0], centre[1], ops)
        deflect = fields.psi(q[0], q[1], centre[0], centre[1], ops)
        cone = fields.cone(obs, scale, radius, eta, ops)
        if not gated:
            return fields.product(cone, factor) + deflect
        gate = fields.gate_term(obs, scale, radius * self.params.psi_reach, eta, ops)
        return fields.product(cone + fields.product(gate, deflect), factor)

    def _virtual(self, q: Point, a: Point, b: Point, factor: Term, ops: Ops) -> Term:
        """The artificial obstacle between two close obstacles (Eq. 6-7)."""
        r = self.params.r
        gap = ops.sqrt((a[0] - b[0]) ** 2 + (a[1] - b[1]) ** 2)
        limit = 2.0 * r * (1.0 if self.variant == "literal" else self.params.pair_reach)
        active = ops.where(gap <= limit, 1.0, 0.0)
        if isinstance(active, float) and active == 0.0:
            return Term(0.0, 0.0, 0.0)
        mid = (0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1]))
        if self.variant == "literal":
            term = self._obstacle(q, mid, factor, 1.0 / (2.0 * r), r, ops, gated=False)
        else:
            reach = 0.5 * gap * self.params.virtual_reach + r
            term = self._obstacle(q, mid, factor, 1.0, reach, ops, gated=True)
        return term.scaled(active)


def make_tapf(context: PlannerContext[TapfParams]) -> TapfPlanner:
    """Khatib's APF (Eq. 1-3) with the scenario's ``planners.tapf``."""
    return TapfPlanner(context.params, context.sizes)


def make_iapf(context: PlannerContext[IapfParams]) -> IapfPlanner:
    """The improved APF, working variant, with the scenario's ``planners.iapf``."""
    return IapfPlanner(context.params, "working", context.sizes)


def make_iapf_literal(context: PlannerContext[IapfParams]) -> IapfPlanner:
    """The improved APF exactly as printed (Eq. 4-8), with the scenario's ``planners.iapf``."""
    return IapfPlanner(context.params, "literal", context.sizes)


#: The paper's fields: a potential to map; sizes only with ``obstacle_size`` set.
_PAPER_OFFERS = Offers(field=True)

TAPF: PlannerDeclaration[TapfParams] = PlannerDeclaration(
    "tapf",
    make_tapf,
    TapfParams,
    "force",
    _PAPER_OFFERS,
    "Khatib's APF (Eq. 1-3), the paper's baseline.",
    style=Style("tab:red", "TAPF"),
)
IAPF: PlannerDeclaration[IapfParams] = PlannerDeclaration(
    "iapf",
    make_iapf,
    IapfParams,
    "force",
    _PAPER_OFFERS,
    "The improved APF (Eq. 4-8), working variant (docs/interpretation.md).",
    style=Style("tab:blue", "IAPF"),
)
IAPF_LITERAL: PlannerDeclaration[IapfParams] = PlannerDeclaration(
    "iapf-literal",
    make_iapf_literal,
    IapfParams,
    "force",
    _PAPER_OFFERS,
    "The improved APF exactly as printed (Eq. 4-8).",
    section="iapf",
    style=Style("tab:green", "IAPF (literal)"),
)
