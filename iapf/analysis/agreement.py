"""The declared agreement verdict between two runs of one scenario on two plants.

The verdict has three parts, each with its own tolerance (:class:`Tolerances`,
defaults :data:`TOLERANCES`):

1. **outcome**: the same termination reason (reached, collision, stuck, timeout, fault);
2. **path**: the paths' discrete Fréchet distance is at most ``frechet_m``
   (:data:`FRECHET_TOLERANCE_M`, 0.10 m, half the default robot's footprint radius);
3. **timing**: the time-aligned RMS distance between the two robots is at most
   ``rms_m`` (:data:`RMS_TOLERANCE_M`), and, when both reached the goal, their times
   to goal differ by at most ``time_to_goal_fraction`` of the reference's time or
   ``time_to_goal_s``, whichever is larger. Fréchet judges the shape of a path only:
   a robot that follows the ideal path late passes it, and fails here.

Two runs **agree** when all three parts hold. When they do not, the verdict is a
**tie** if the ideal run is itself bistable: repeated from starts moved by 1 mm or
turned by 1 mrad (:mod:`iapf.analysis.ties`), it changes outcome or path by more than
the tolerances, and the two runs of the pair agree with two different ways the ideal takes.
Which way the scene falls is then decided by round-off, not by contact dynamics.
Ties are reported apart from disagreements. The probe is run only for a pair that
would otherwise disagree.

Every job judges through :func:`judge`, on runs given as :class:`Judged` (from a
:class:`~iapf.sim.loop.RunResult` or a stored :class:`~iapf.sim.record.RunRecord`).
The verdict's ``agreement`` names the parts that failed (``"agrees"``, ``"tie"``,
or e.g. ``"timing"``, ``"outcome+path"``); its ``reason`` gives the figures, and,
after a failure, the physics figures that explain it (torque saturation, wheel slip,
skid) of each physics run of the pair.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Final

import numpy as np
from numpy.typing import ArrayLike, NDArray

from iapf.analysis.deviation import discrete_frechet, time_aligned_rms

if TYPE_CHECKING:
    from iapf.sim.loop import RunResult
    from iapf.sim.record import RunRecord

#: Largest discrete Fréchet distance [m] between two agreeing runs' paths.
FRECHET_TOLERANCE_M: Final = 0.10
#: Largest time-aligned RMS distance [m] between two agreeing runs.
RMS_TOLERANCE_M: Final = 0.25
#: Largest difference of time to goal, as a fraction of the reference's time.
TIME_TO_GOAL_FRACTION: Final = 0.05
#: Smallest allowed difference of time to goal [s] (short runs).
TIME_TO_GOAL_FLOOR_S: Final = 1.0
#: The verdict's label of an agreeing pair and of a tie.
AGREES: Final = "agrees"
TIE: Final = "tie"
#: Parts of the verdict, in the order they are judged and named.
PARTS: Final = ("outcome", "path", "timing")
#: Physics figures that travel with a failed verdict: run extra -> how it is said.
PHYSICS_FIGURES: Final[Mapping[str, str]] = {
    "torque_saturated_fraction": "torque saturated {:.1%} of ticks",
    "slip_peak_mps": "slip peak {:.2f} m/s",
    "skid_peak_mps": "skid peak {:.2f} m/s",
}


#: Share of driver ticks with a motor at its torque envelope from which the motors
#: count as loaded (1 %: at the defaults every paper scene gives 0.0 %).
SATURATED_FRACTION: Final = 0.01
#: Peak wheel slip [m/s] from which traction counts as reached (0.2 m/s: several times
#: the 0.03 m/s of the defaults in Bullet, below the 0.5 m/s fault threshold).
SLIP_LOADED_MPS: Final = 0.2


class AgreementError(ValueError):
    """A tolerance of the verdict is not a positive number."""


@dataclass(frozen=True, slots=True)
class Tolerances:
    """The tolerance of each part of the verdict (see the module doc).

    Attributes
    ----------
    frechet_m
        Largest discrete Fréchet distance of agreeing paths [m], > 0.
    rms_m
        Largest time-aligned RMS distance of agreeing runs [m], > 0; ``inf`` drops it.
    time_to_goal_fraction
        Largest time-to-goal difference as a fraction of the reference's time, > 0.
    time_to_goal_s
        Smallest allowed time-to-goal difference [s], > 0; with the fraction ``inf``
        the time to goal is not judged.
    """

    frechet_m: float = FRECHET_TOLERANCE_M
    rms_m: float = RMS_TOLERANCE_M
    time_to_goal_fraction: float = TIME_TO_GOAL_FRACTION
    time_to_goal_s: float = TIME_TO_GOAL_FLOOR_S

    def __post_init__(self) -> None:
        for name in ("frechet_m", "rms_m", "time_to_goal_fraction", "time_to_goal_s"):
            value = getattr(self, name)
            if not value > 0.0:  # NaN fails too
                raise AgreementError(f"tolerance {name} must be positive, got {value!r}")

    def time_allowed_s(self, reference_s: float) -> float:
        """Largest time-to-goal difference [s] for a reference time [s]."""
        return max(self.time_to_goal_s, self.time_to_goal_fraction * reference_s)

    def without_timing(self) -> Tolerances:
        """The same tolerances with the timing part dropped (outcome and path only)."""
        return Tolerances(self.frechet_m, math.inf, math.inf, math.inf)


#: The declared tolerances.
TOLERANCES: Final = Tolerances()


@dataclass(frozen=True)
class Judged:
    """One run as the verdict sees it.

    Attributes
    ----------
    plant
        The plant's name.
    reason
        The termination reason's value (``"reached"``, ...).
    time_to_goal_s
        Time to goal [s]; NaN when the goal was not reached.
    t
        Sample times [s], shape (S+1,); None when the pair's deviation is given.
    xy
        Positions [m], shape (S+1, 2); None when the pair's deviation is given.
    extras
        The run's physics figures by name (empty for the ideal plant).
    """

    plant: str
    reason: str
    time_to_goal_s: float
    t: NDArray[np.float64] | None = None
    xy: NDArray[np.float64] | None = None
    extras: Mapping[str, float] = field(default_factory=dict)

    @classmethod
    def of_result(cls, result: RunResult) -> Judged:
        """A finished run with its samples."""
        traj = result.trajectory
        return cls(
            result.plant,
            result.reason.value,
            result.metrics.time_to_goal_s,
            traj.t,
            traj.xy,
            _figures(result.extras.items()),
        )

    @classmethod
    def of_record(
        cls, record: RunRecord, samples: Mapping[str, NDArray[np.float64]] | None = None
    ) -> Judged:
        """A stored run (done), with its samples (``t``, ``x``, ``y``) when given."""
        if record.metrics is None:
            raise ValueError(f"{record.scenario}/{record.planner}/{record.plant}: run failed")
        t = xy = None
        if samples is not None:
            t = np.asarray(samples["t"], dtype=float)
            xy = np.stack([samples["x"], samples["y"]], axis=-1).astype(float)
        return cls(
            record.plant,
            record.reason,
            record.metrics.time_to_goal_s,
            t,
            xy,
            _figures(record.extras),
        )


def _figures(extras: object) -> dict[str, float]:
    """The :data:`PHYSICS_FIGURES` among a run's extras."""
    pairs = dict(extras)  # type: ignore[call-overload]
    return {k: float(pairs[k]) for k in PHYSICS_FIGURES if isinstance(pairs.get(k), int | float)}


@dataclass(frozen=True, slots=True)
class Agreement:
    """The verdict on two runs, and why when they do not agree.

    Attributes
    ----------
    agrees
        All three parts hold (False for a tie too: a tie is not an agreement).
    frechet_m
        Discrete Fréchet distance between the two paths [m].
    reason
        Empty when the runs agree; otherwise each failed part with its figures, the
        physics figures of the pair, and for a tie what the ideal did when moved.
    agreement
        ``"agrees"``, ``"tie"``, or the failed parts joined by ``+`` (:data:`PARTS`).
    rms_m
        Time-aligned RMS distance [m].
    time_delta_s
        Other's time to goal minus the reference's [s]; NaN unless both reached.
    """

    agrees: bool
    frechet_m: float
    reason: str
    agreement: str = AGREES
    rms_m: float = math.nan
    time_delta_s: float = math.nan

    @property
    def tie(self) -> bool:
        """The pair differs only because the ideal run is bistable."""
        return self.agreement == TIE

    @property
    def disagrees(self) -> bool:
        """The pair differs and it is not a tie: the plants changed the result."""
        return not self.agrees and not self.tie

    @property
    def failed(self) -> tuple[str, ...]:
        """The parts that failed (empty when agreeing or tied)."""
        if self.agreement in (AGREES, TIE):
            return ()
        return tuple(self.agreement.split("+"))

    def columns(self) -> dict[str, bool | str]:
        """The run record's verdict columns: ``agrees``, ``agreement``, ``agreement_why``."""
        return {"agrees": self.agrees, "agreement": self.agreement, "agreement_why": self.reason}


@dataclass(frozen=True)
class Branches:
    """The ways the ideal run of a scene can go when its start moves by about 1 mm.

    Attributes
    ----------
    runs
        The unmoved ideal run, then each moved run that ended differently or left
        its path; empty when the ideal is not bistable.
    why
        What the moved runs did, in words ("" when not bistable).
    """

    runs: tuple[Judged, ...] = ()
    why: str = ""


#: The ideal run's branches, probed only for a pair that would disagree.
TieProbe = Callable[[], Branches]


def judge(
    reference: Judged,
    other: Judged,
    *,
    deviation: tuple[float, float] | None = None,
    probe: TieProbe | None = None,
    tolerances: Tolerances = TOLERANCES,
) -> Agreement:
    """The verdict of the module doc on two runs of the same scenario and planner.

    Parameters
    ----------
    reference, other
        The two runs (the ideal one first when the pair has it).
    deviation
        The pair's (Fréchet, time-aligned RMS) [m] when already measured; otherwise
        both runs must carry their samples.
    probe
        Called only when the pair would disagree: the ideal run's branches
        (:func:`iapf.analysis.ties.tie_probe`). The pair is a tie when the ideal is
        bistable and the two runs agree with two different branches (both runs need
        their samples then): the plants took different ways round, each a way the
        ideal itself takes.
    tolerances
        The tolerance of each part.
    """
    if deviation is None:
        if reference.xy is None or other.xy is None or reference.t is None or other.t is None:
            raise ValueError("judge needs both runs' samples or the pair's deviation")
        deviation = (
            discrete_frechet(reference.xy, other.xy),
            time_aligned_rms(reference.t, reference.xy, other.t, other.xy),
        )
    frechet, rms = deviation
    failed: dict[str, str] = {}
    if reference.reason != other.reason:
        failed["outcome"] = (
            f"outcome {reference.plant} {reference.reason} vs {other.plant} {other.reason}"
        )
    if not frechet <= tolerances.frechet_m:
        failed["path"] = f"Fréchet {frechet:.3f} m > {tolerances.frechet_m:g} m"
    timing = []
    if not rms <= tolerances.rms_m:
        timing.append(f"time-aligned RMS {rms:.3f} m > {tolerances.rms_m:g} m")
    delta = other.time_to_goal_s - reference.time_to_goal_s  # NaN unless both reached
    allowed = tolerances.time_allowed_s(reference.time_to_goal_s)
    if math.isfinite(delta) and not abs(delta) <= allowed:
        timing.append(
            f"time to goal {reference.time_to_goal_s:.1f} s vs {other.time_to_goal_s:.1f} s "
            f"({delta:+.1f} s, allowed {allowed:.1f} s)"
        )
    if timing:
        failed["timing"] = "timing: " + ", ".join(timing)
    if not failed:
        return Agreement(True, frechet, "", AGREES, rms, delta)
    reason = "; ".join(failed[p] for p in PARTS if p in failed)
    physics = _physics_text(reference, other)
    if physics:
        reason += f" ({physics})"
    branches = probe() if probe is not None else Branches()
    if branches.runs:
        on_a, on_b = (_on_ways(branches, run, tolerances) for run in (reference, other))
        ways_a, ways_b = ({i for i, v in enumerate(on) if v.agrees} for on in (on_a, on_b))
        if any(i != j for i in ways_a for j in ways_b):
            why = f"tie: {branches.why}, the two runs follow two of its ways; differs by {reason}"
            return Agreement(False, frechet, why, TIE, rms, delta)
        reason += (
            f"; {branches.why}, but the two runs do not follow two of its ways ("
            + ", ".join(_nearest_way(run, on) for run, on in ((reference, on_a), (other, on_b)))
            + ")"
        )
    label = "+".join(p for p in PARTS if p in failed)
    return Agreement(False, frechet, reason, label, rms, delta)


def _on_ways(branches: Branches, run: Judged, tolerances: Tolerances) -> list[Agreement]:
    """The verdict of ``run`` against each of the branches, in order."""
    return [judge(branch, run, tolerances=tolerances) for branch in branches.runs]


def _nearest_way(run: Judged, on_ways: list[Agreement]) -> str:
    """Which way of the ideal ``run`` follows, or is nearest, in words."""
    k = min(range(len(on_ways)), key=lambda i: on_ways[i].frechet_m)
    way = "the unmoved ideal's way" if k == 0 else "a moved ideal's way"
    verb = "follows" if on_ways[k].agrees else "follows none, nearest"
    return f"{run.plant} {verb} {way} (Fréchet {on_ways[k].frechet_m:.3f} m)"


def _physics_text(*runs: Judged) -> str:
    """The physics figures of each run that has them, e.g. ``bullet: slip peak 0.43 m/s``."""
    said = []
    for run in runs:
        if run.extras:
            figures = ", ".join(
                PHYSICS_FIGURES[k].format(v) for k, v in run.extras.items() if k in PHYSICS_FIGURES
            )
            said.append(f"{run.plant}: {figures}")
    return "; ".join(said)


def judge_agreement(
    reference: RunResult,
    other: RunResult,
    tolerances: Tolerances = TOLERANCES,
    probe: TieProbe | None = None,
) -> Agreement:
    """:func:`judge` on two finished runs of the same scenario (e.g. kinematic and Bullet)."""
    return judge(
        Judged.of_result(reference), Judged.of_result(other), probe=probe, tolerances=tolerances
    )


def judge_paths(
    reference: tuple[str, str, ArrayLike],
    other: tuple[str, str, ArrayLike],
    tolerance_m: float = FRECHET_TOLERANCE_M,
) -> Agreement:
    """Outcome and path only, on ``(plant, reason, path)`` triples without times.

    For paths that carry no time (a comparison of shapes); runs are judged by
    :func:`judge`, which sees timing too.
    """
    (plant_a, reason_a, path_a), (plant_b, reason_b, path_b) = reference, other
    frechet = discrete_frechet(path_a, path_b)
    a, b = Judged(plant_a, reason_a, math.nan), Judged(plant_b, reason_b, math.nan)
    return judge(
        a,
        b,
        deviation=(frechet, 0.0),
        tolerances=Tolerances(frechet_m=tolerance_m).without_timing(),
    )


def verdict_rule(tolerances: Tolerances = TOLERANCES) -> str:
    """The verdict in one sentence, with its tolerances (for report pages)."""
    t = tolerances
    return (
        "Two runs agree when they end for the same reason (outcome), their paths' "
        f"discrete Fréchet distance is at most {t.frechet_m:g} m (path), and their "
        f"time-aligned RMS distance is at most {t.rms_m:g} m and their times to goal "
        f"differ by at most {t.time_to_goal_fraction:.0%} or {t.time_to_goal_s:g} s "
        "(timing); a pair that differs only because the ideal run changes side or "
        "outcome when its start moves 1 mm or turns 1 mrad is a tie "
        "(`iapf/analysis/agreement.py`)."
    )


def loads(extras: Mapping[str, float]) -> tuple[str, ...]:
    """What a physics run's figures say it loaded: ``"motors"`` (torque saturated at
    least :data:`SATURATED_FRACTION` of the time), ``"traction"`` (slip peak at least
    :data:`SLIP_LOADED_MPS`); empty when neither."""
    found = []
    if extras.get("torque_saturated_fraction", 0.0) >= SATURATED_FRACTION:
        found.append("motors")
    if extras.get("slip_peak_mps", 0.0) >= SLIP_LOADED_MPS:
        found.append("traction")
    return tuple(found)


def stress_note(runs: Iterable[Mapping[str, float]]) -> str:
    """A sentence for a report when none of the physics runs ``runs`` (their figures)
    loaded the motors or the traction, so their verdicts say nothing about either;
    "" when some did."""
    figures = list(runs)
    if not figures or any(loads(f) for f in figures):
        return ""
    sat = max(f.get("torque_saturated_fraction", 0.0) for f in figures)
    slip = max(f.get("slip_peak_mps", 0.0) for f in figures)
    return (
        f"These scenes do not stress the robot: no physics run saturated its motors "
        f"(at most {sat:.1%} of ticks, loaded from {SATURATED_FRACTION:.0%}) or reached "
        f"traction (slip peak at most {slip:.2f} m/s, loaded from {SLIP_LOADED_MPS:g} m/s), "
        "so the verdicts test the planner's path under contact, not the motors or the tyres."
    )


@dataclass(frozen=True)
class EnvelopeCell:
    """One judged pair of runs of the validation envelope: a setting, a scene, a planner,
    two plants, the verdict of :func:`judge` and the other run's physics figures."""

    axis: str
    value: float
    env: str
    planner: str
    reference: str
    other: str
    reference_reason: str
    other_reason: str
    frechet_m: float
    agrees: bool
    why: str
    agreement: str = AGREES
    rms_m: float = math.nan
    time_delta_s: float = math.nan
    torque_saturated_fraction: float = math.nan
    slip_peak_mps: float = math.nan
