"""Run metrics: the paper's Eq. 15 (D_trav, E_rg, D_min) and ours."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Protocol

import numpy as np
from numpy.typing import NDArray

if TYPE_CHECKING:
    from iapf.world.scenario import Scenario


class Samples(Protocol):
    """What the metrics read of a sampled run (:class:`iapf.sim.loop.Trajectory` has it).

    A protocol rather than an import of the loop, which imports this module.
    """

    @property
    def t(self) -> NDArray[np.float64]:
        """Time [s], shape (S+1,)."""
        ...

    @property
    def xy(self) -> NDArray[np.float64]:
        """Positions [m], shape (S+1, 2)."""
        ...

    @property
    def theta(self) -> NDArray[np.float64]:
        """Headings [rad], shape (S+1,)."""
        ...

    @property
    def obstacles(self) -> NDArray[np.float64]:
        """Obstacle centres at each sample [m], shape (S+1, K, 2)."""
        ...


@dataclass(frozen=True, slots=True)
class Metrics:
    """Summary of one run.

    Attributes
    ----------
    d_trav_m
        Distance travelled ``sum ||q_k - q_{k-1}||`` (Eq. 15) [m].
    e_rg_m
        Final distance to the goal ``||q_end - q_g||`` (Eq. 15) [m].
    d_min_m
        Smallest robot-centre to obstacle-centre distance over the run, as the paper
        (Eq. 15) [m]; inf without obstacles.
    clearance_min_m
        Smallest surface-to-surface gap between the robot's footprint and an obstacle
        [m]; negative means overlap.
    reached
        The goal was reached.
    collided
        The footprint overlapped an obstacle at some sample.
    time_to_goal_s
        Time at which the goal was reached [s]; NaN if it was not.
    steps
        Control steps taken.
    sim_time_s
        Simulated time at the end [s].
    """

    d_trav_m: float
    e_rg_m: float
    d_min_m: float
    clearance_min_m: float
    reached: bool
    collided: bool
    time_to_goal_s: float
    steps: int
    sim_time_s: float


def compute_metrics(traj: Samples, scenario: Scenario, *, reached: bool) -> Metrics:
    """Metrics of a sampled run (see :class:`Metrics`)."""
    xy = traj.xy
    d_trav = float(np.sum(np.linalg.norm(np.diff(xy, axis=0), axis=1)))
    e_rg = math.hypot(xy[-1, 0] - scenario.goal.x, xy[-1, 1] - scenario.goal.y)
    if traj.obstacles.shape[1]:
        dist = np.linalg.norm(xy[:, None, :] - traj.obstacles, axis=-1)
        radii = np.array([o.radius for o in scenario.obstacles])
        footprint = scenario.robot.footprint
        if footprint.is_box:
            gaps = footprint.gaps(xy[:, 0], xy[:, 1], traj.theta, traj.obstacles, radii)
        else:
            gaps = dist - radii[None, :] - footprint.radius
        d_min, clearance = float(dist.min()), float(gaps.min())
    else:
        d_min = clearance = math.inf
    t_end = float(traj.t[-1])
    return Metrics(
        d_trav_m=d_trav,
        e_rg_m=e_rg,
        d_min_m=d_min,
        clearance_min_m=clearance,
        reached=reached,
        collided=clearance < 0.0,
        time_to_goal_s=t_end if reached else math.nan,
        steps=len(traj.t) - 1,
        sim_time_s=t_end,
    )
