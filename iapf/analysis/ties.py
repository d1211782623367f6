"""Ties: is the ideal run of a scene bistable, so that round-off decides its side?

An obstacle exactly on the start-goal line can be passed on either side; which one
the ideal robot takes is then decided by round-off, and a physics run that passes on
the other side differs from it by metres without any contact dynamics being to blame.
The probe repeats the ideal (kinematic) run from four starts near the scene's own
(:func:`moved_starts`): moved by :data:`PROBE_OFFSET_M` (1 mm) to either side of the
start-goal line, and turned by :data:`PROBE_TURN_RAD` (1 mrad) either way. It calls
the scene bistable when one of them ends differently or leaves the unmoved ideal path
by more than the path tolerance (:mod:`iapf.analysis.agreement`). One millimetre and
one milliradian are far below what the verdict tolerates (0.10 m), so a scene that is
not bistable gives the same run four times. A pair is then a tie only if its two runs
follow two different ways of the ideal (:func:`iapf.analysis.agreement.judge`): a
physics run that goes round the other side and also drifts from that way is still a
disagreement, and so is one that keeps the ideal's own way and drifts from it.
"""

from __future__ import annotations

import math
from typing import Final

from iapf.analysis.agreement import FRECHET_TOLERANCE_M, Branches, Judged
from iapf.analysis.deviation import discrete_frechet
from iapf.sim.loop import simulate
from iapf.sim.plant import KinematicPlant
from iapf.world.scenario import Scenario

#: How far [m] the probe moves the start, perpendicular to the start-goal line.
PROBE_OFFSET_M: Final = 1e-3
#: How far [rad] the probe turns the start's heading.
PROBE_TURN_RAD: Final = 1e-3


def moved_starts(
    scenario: Scenario, offset_m: float = PROBE_OFFSET_M, turn_rad: float = PROBE_TURN_RAD
) -> dict[str, Scenario]:
    """``scenario`` with its start moved by ``offset_m`` [m] to each side of the
    start-goal line and turned by ``turn_rad`` [rad] each way, by what was done
    (``"moved 1 mm left"``, ``"moved 1 mm right"``, ``"turned 1 mrad left"``,
    ``"turned 1 mrad right"``)."""
    start, goal = scenario.start, scenario.goal
    dx, dy = goal.x - start.x, goal.y - start.y
    norm = math.hypot(dx, dy) or 1.0
    nx, ny = -dy / norm, dx / norm  # the left normal
    mm, mrad = f"{offset_m * 1e3:g} mm", f"{turn_rad * 1e3:g} mrad"
    poses = {}
    for side, s in (("left", 1.0), ("right", -1.0)):
        poses[f"moved {mm} {side}"] = {
            "x": start.x + s * offset_m * nx,
            "y": start.y + s * offset_m * ny,
        }
    for side, s in (("left", 1.0), ("right", -1.0)):
        poses[f"turned {mrad} {side}"] = {"theta": start.theta + s * turn_rad}
    return {
        label: scenario.model_copy(update={"start": start.model_copy(update=pose)})
        for label, pose in poses.items()
    }


def bistability(
    ideal: Judged, moved: dict[str, Judged], tolerance_m: float = FRECHET_TOLERANCE_M
) -> Branches:
    """The branches of ``ideal`` among its ``moved`` runs (by what was done to the
    start, :func:`moved_starts`): none when every moved run ends as ``ideal`` did and
    stays within ``tolerance_m`` [m] (Fréchet) of its path."""
    if ideal.xy is None:
        raise ValueError("bistability needs the ideal run's samples")
    changed, said = [], []
    for label, run in moved.items():
        assert run.xy is not None
        if run.reason != ideal.reason:
            said.append(f"{label} it ends {run.reason}, not {ideal.reason}")
        elif not (gap := discrete_frechet(ideal.xy, run.xy)) <= tolerance_m:
            said.append(f"{label} its path shifts {gap:.2f} m")
        else:
            continue
        changed.append(run)
    if not changed:
        return Branches()
    return Branches((ideal, *changed), "the ideal run is bistable (" + "; ".join(said) + ")")


def tie_probe(scenario: Scenario, planner: str, ideal: Judged) -> Branches:
    """:func:`bistability` of ``planner``'s ideal run ``ideal`` of ``scenario``, found by
    running the kinematic plant from the four nearby starts (:func:`moved_starts`)."""
    runs = {
        label: Judged.of_result(simulate(s, planner, KinematicPlant()))
        for label, s in moved_starts(scenario).items()
    }
    return bistability(ideal, runs)
