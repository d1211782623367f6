"""The BARN Challenge's judgement of one run: outcome, success, time and score.

As the challenge's ``run.py`` (``Daffan/the-barn-challenge``, commit bf5a226) defines
them, with the task of :data:`iapf.world.barn.TASK`:

- success: the robot came within ``success_radius`` (1 m) of the goal, without a
  collision, within ``time_limit`` (100 s);
- the time ``t`` of a run: when it ended (reached the goal, collided, or was cut);
- the optimal time ``T = L / 2``: the optimal path length over the 2 m/s top speed;
- the score: ``success * T / clip(t, 2 T, 8 T)``, so 0.5 at best (a run in 2 T or
  less), ``1 / 16`` at 8 T or more, and 0 for any failure.

The package's runs end for one of its own reasons; :func:`judge_barn_run` maps them
onto the challenge's three outcomes (success, collision, timeout) and keeps the
package's reason beside: a ``stuck`` run (no progress for the stuck window) is a
timeout to the challenge, ended early; a ``fault`` (a physics plant's tip or slip)
is neither success nor collision, and counts as a failure.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Final, Literal

import numpy as np

from iapf.world.barn import TASK, BarnTask

#: The challenge's outcome of a run.
BarnOutcome = Literal["success", "collision", "timeout", "fault"]
OUTCOMES: Final[tuple[BarnOutcome, ...]] = ("success", "collision", "timeout", "fault")


def barn_score(
    success: bool, time_s: float, optimal_length_m: float, task: BarnTask = TASK
) -> float:
    """``success * T / clip(t, 2 T, 8 T)`` with ``T = L / optimal_speed`` (run.py).

    Parameters
    ----------
    success
        Whether the run succeeded (a failure scores 0 whatever its time).
    time_s
        The run's time t [s].
    optimal_length_m
        The world's optimal path length L [m] (:func:`iapf.world.barn.optimal_path_length`).
    task
        The task (its ``optimal_speed``).

    Raises
    ------
    ValueError
        A length that is not positive and finite, or a success with a time that is not
        finite and non-negative.
    """
    if not (math.isfinite(optimal_length_m) and optimal_length_m > 0):
        raise ValueError(f"optimal path length must be positive, got {optimal_length_m!r}")
    if not success:
        return 0.0
    if not (math.isfinite(time_s) and time_s >= 0):
        raise ValueError(f"a successful run needs a finite time >= 0, got {time_s!r}")
    optimal = optimal_length_m / task.optimal_speed
    return float(optimal / np.clip(time_s, 2 * optimal, 8 * optimal))


@dataclass(frozen=True, slots=True)
class BarnJudgement:
    """The challenge's account of one run.

    Attributes
    ----------
    outcome
        ``success``, ``collision``, ``timeout`` (the package's ``timeout`` and ``stuck``)
        or ``fault``.
    reason
        The package's termination reason (``reached``, ``collision``, ``stuck``, ...).
    success
        The challenge's success: within the success radius, no collision, in time.
    time_s
        The run's time t [s]: when it reached the goal, else when it ended.
    score
        ``success * T / clip(t, 2 T, 8 T)``.
    """

    outcome: BarnOutcome
    reason: str
    success: bool
    time_s: float
    score: float


def judge_barn_run(
    reason: str,
    *,
    final_distance_m: float,
    collided: bool,
    time_to_goal_s: float,
    end_time_s: float,
    optimal_length_m: float,
    task: BarnTask = TASK,
) -> BarnJudgement:
    """Judge one finished run by the challenge's rules (module docstring).

    Success is decided from the run's figures, not from its reason alone: the final
    distance within the success radius, no collision at any sample, and the time
    within the limit. A run whose reason is ``reached`` but which fails one of those
    (a looser goal tolerance, a brush with an obstacle) is not a success.

    Parameters
    ----------
    reason
        The package's termination reason value.
    final_distance_m
        Distance from the robot to the goal at the end [m].
    collided
        Whether the footprint overlapped an obstacle at some sample.
    time_to_goal_s
        When the goal was reached [s] (NaN if it was not).
    end_time_s
        Simulated time at the end of the run [s].
    optimal_length_m
        The world's optimal path length L [m].
    task
        The task (success radius, time limit, optimal speed).
    """
    reached = reason == "reached" and math.isfinite(time_to_goal_s)
    time_s = time_to_goal_s if reached else end_time_s
    success = (
        reached
        and not collided
        and final_distance_m <= task.success_radius
        and time_s <= task.time_limit
    )
    outcome: BarnOutcome
    if success:
        outcome = "success"
    elif collided or reason == "collision":
        outcome = "collision"
    elif reason == "fault":
        outcome = "fault"
    else:
        outcome = "timeout"
    score = barn_score(success, time_s, optimal_length_m, task)
    return BarnJudgement(outcome, reason, success, float(time_s), score)
