"""Summaries: the Wilson interval against known values, group statistics, CSV cells."""

from __future__ import annotations

import csv
import math
from pathlib import Path
from typing import Any

import pytest

from iapf.batch import summarize, wilson_interval
from iapf.batch.summary import write_summary_csv
from iapf.sim.metrics import Metrics
from iapf.sim.record import METRIC_COLUMNS, RunRecord


@pytest.mark.parametrize(
    ("k", "n", "low", "high"),
    [
        # Wilson score interval without continuity correction, z = 1.959964, as
        # R's binom::binom.wilson gives; 0/n has the closed form z^2 / (n + z^2).
        (5, 10, 0.2365931, 0.7634069),
        (0, 10, 0.0, 0.2775328),
        (10, 10, 0.7224672, 1.0),
        (1, 10, 0.0178762, 0.4041500),
        (500, 1000, 0.4690696, 0.5309304),
    ],
)
def test_wilson_interval_matches_known_values(k: int, n: int, low: float, high: float) -> None:
    lo, hi = wilson_interval(k, n)
    assert lo == pytest.approx(low, abs=5e-7)
    assert hi == pytest.approx(high, abs=5e-7)
    assert lo <= k / n <= hi


@pytest.mark.parametrize(("k", "n"), [(0, 1), (3, 7), (81, 263), (999, 1000)])
def test_wilson_bounds_solve_the_score_equation(k: int, n: int) -> None:
    """Both bounds p satisfy (p - k/n)^2 = z^2 p (1 - p) / n (unless clamped at 0 or 1)."""
    z = 1.959963984540054
    for p in wilson_interval(k, n):
        if 0.0 < p < 1.0:
            assert (p - k / n) ** 2 == pytest.approx(z * z * p * (1 - p) / n, rel=1e-9)


def test_wilson_interval_edge_cases() -> None:
    assert all(math.isnan(v) for v in wilson_interval(0, 0))
    with pytest.raises(ValueError, match="successes"):
        wilson_interval(3, 2)


def _record(planner: str, plant: str, reached: bool, **kw: Any) -> RunRecord:
    """A stored run: metric names in ``kw`` set its metrics, the rest its fields."""
    metrics: dict[str, Any] = {
        "d_trav_m": 10.0,
        "e_rg_m": 0.05,
        "d_min_m": 1.0,
        "clearance_min_m": 0.3,
        "reached": reached,
        "collided": False,
        "time_to_goal_s": 20.0 if reached else math.nan,
        "steps": 100,
        "sim_time_s": 20.0,
    }
    metrics |= {k: v for k, v in kw.items() if k in METRIC_COLUMNS}
    fields: dict[str, Any] = {
        "run_hash": f"{planner}{plant}{len(kw)}{reached}",
        "pair_key": "p",
        "overrides": (("xi", 2.0),),
        "worker": "h:1",
        "trajectory": "t.npz",
        "finished_at": "now",
    }
    fields |= {k: v for k, v in kw.items() if k not in METRIC_COLUMNS}
    return RunRecord(
        scenario="s",
        planner=planner,
        plant=plant,
        reason="reached" if reached else "stuck",
        message="",
        metrics=None if fields.get("status") == "failed" else Metrics(**metrics),
        wall_time_s=0.1,
        n_obstacles=1,
        **fields,
    )


def test_summary_statistics_and_csv(tmp_path: Path) -> None:
    records = [
        _record("iapf", "kinematic", True, d_trav_m=10.0, d_min_m=1.0, time_to_goal_s=20.0),
        _record("iapf", "kinematic", True, d_trav_m=12.0, d_min_m=2.0, time_to_goal_s=24.0),
        _record("iapf", "kinematic", False, d_trav_m=99.0, d_min_m=3.0, collided=True),
        _record("iapf", "kinematic", False, status="failed", error="boom"),
        _record("iapf", "bullet", True, frechet_to_ideal_m=0.02, rms_to_ideal_m=0.01),
        _record("iapf", "bullet", True, frechet_to_ideal_m=0.04, rms_to_ideal_m=0.03),
    ]
    (kin,) = (s for s in summarize(records) if s.plant == "kinematic")
    assert (kin.runs, kin.failed, kin.successes) == (3, 1, 2)
    assert kin.success_rate == pytest.approx(2 / 3)
    assert (kin.success_ci95_low, kin.success_ci95_high) == wilson_interval(2, 3)
    assert kin.collision_rate == pytest.approx(1 / 3)
    assert kin.d_trav_mean_m == pytest.approx(11.0)  # over the runs that arrived
    assert kin.d_trav_std_m == pytest.approx(math.sqrt(2.0))
    assert kin.d_min_mean_m == pytest.approx(2.0)  # over every finished run
    assert kin.time_to_goal_mean_s == pytest.approx(22.0)
    assert kin.deviation_pairs == 0
    assert math.isnan(kin.frechet_median_m)
    (bul,) = (s for s in summarize(records) if s.plant == "bullet")
    assert bul.deviation_pairs == 2
    assert bul.frechet_median_m == pytest.approx(0.03)
    assert bul.frechet_max_m == pytest.approx(0.04)

    write_summary_csv(tmp_path / "summary.csv", summarize(records))
    with (tmp_path / "summary.csv").open() as fh:
        summary = list(csv.DictReader(fh))
    assert [(s["planner"], s["plant"]) for s in summary] == [
        ("iapf", "bullet"),
        ("iapf", "kinematic"),
    ]


def test_summary_counts_the_verdicts_of_its_runs() -> None:
    records = [
        _record("iapf", "bullet", True, run_hash="a"),
        _record("iapf", "bullet", True, run_hash="b"),
        _record("iapf", "bullet", True, run_hash="c"),
        _record("iapf", "bullet", False, run_hash="d"),
        _record("iapf", "kinematic", True, run_hash="e"),  # the reference: never judged
    ]
    verdicts = {"a": "agrees", "b": "tie", "c": "timing", "d": "outcome+path"}
    by_plant = {s.plant: s for s in summarize(records, verdicts)}
    bullet = by_plant["bullet"]
    assert (bullet.agreeing, bullet.ties, bullet.disagreeing) == (1, 1, 2)
    kinematic = by_plant["kinematic"]
    assert (kinematic.agreeing, kinematic.ties, kinematic.disagreeing) == (0, 0, 0)
    assert summarize(records)[0].disagreeing == 0  # nothing judged, nothing counted
