"""The run record: one set of columns, one NaN/inf convention, one runs-CSV writer."""

from __future__ import annotations

import csv
import json
import math
import sqlite3
from pathlib import Path

import pytest

from iapf.sim.metrics import Metrics
from iapf.sim.record import (
    RUN_COLUMNS,
    RunRecord,
    batch_columns,
    cell_text,
    float_from_json,
    float_from_sql,
    json_value,
    sql_value,
    summary_json,
    write_runs_csv,
)


def _metrics(**kw: float | bool | int) -> Metrics:
    values: dict[str, float | bool | int] = {
        "d_trav_m": 10.123456789,
        "e_rg_m": 0.05,
        "d_min_m": math.inf,
        "clearance_min_m": math.inf,
        "reached": True,
        "collided": False,
        "time_to_goal_s": 20.0,
        "steps": 2000,
        "sim_time_s": 20.0,
    }
    values.update(kw)
    return Metrics(**values)  # type: ignore[arg-type]


def _record(**kw: object) -> RunRecord:
    values: dict[str, object] = {
        "scenario": "S",
        "planner": "iapf",
        "plant": "kinematic",
        "reason": "reached",
        "message": "within 0.1 m of the goal",
        "metrics": _metrics(),
        "wall_time_s": 0.25,
    }
    values.update(kw)
    return RunRecord(**values)  # type: ignore[arg-type]


@pytest.mark.parametrize(
    ("value", "cell", "as_json", "as_sql"),
    [
        (math.nan, "", None, None),
        (math.inf, "inf", "inf", math.inf),
        (-math.inf, "-inf", "-inf", -math.inf),
        (1.5, "1.5", 1.5, 1.5),
        (True, "true", True, 1),
        (None, "", None, None),
    ],
)
def test_one_convention_for_every_output(
    value: float | bool | None, cell: str, as_json: object, as_sql: object
) -> None:
    assert cell_text(value) == cell
    assert json_value(value) == as_json
    assert sql_value(value) == as_sql


@pytest.mark.parametrize("value", [math.nan, math.inf, -math.inf, 2.5])
def test_json_and_sqlite_read_back_what_was_written(value: float, tmp_path: Path) -> None:
    back = float_from_json(json.loads(json.dumps(json_value(value), allow_nan=False)))
    db = sqlite3.connect(tmp_path / "x.sqlite")
    db.execute("CREATE TABLE t (v REAL)")
    db.execute("INSERT INTO t VALUES (?)", (sql_value(value),))
    stored = float_from_sql(db.execute("SELECT v FROM t").fetchone()[0])
    db.close()
    for got in (back, stored):
        assert (math.isnan(got) and math.isnan(value)) or got == value


def test_evaluate_columns_and_formats(tmp_path: Path) -> None:
    rec = _record(metrics=_metrics(time_to_goal_s=math.nan, reached=False), reason="stuck")
    write_runs_csv(tmp_path / "runs.csv", [rec])
    with (tmp_path / "runs.csv").open() as fh:
        (row,) = list(csv.DictReader(fh))
    assert tuple(row) == RUN_COLUMNS
    assert row["d_trav_m"] == "10.123457"
    assert row["d_min_m"] == "inf"  # a scene without obstacles: infinitely far, not missing
    assert row["time_to_goal_s"] == ""  # never reached: no value
    assert row["sim_time_s"] == "20.000"
    assert row["wall_time_s"] == "0.2500"
    assert row["reached"] == "false"
    assert row["frechet_to_ideal_m"] == ""


def test_batch_columns_hold_sweeps_extras_and_failed_runs(tmp_path: Path) -> None:
    done = _record(run_hash="a", overrides=(("xi", 2.0),), extras=(("peak_tilt_rad", 0.1),))
    failed = _record(run_hash="b", status="failed", error="boom", metrics=None, reason="")
    records = [done, failed]
    write_runs_csv(tmp_path / "runs.csv", records, batch_columns(records))
    with (tmp_path / "runs.csv").open() as fh:
        a, b = list(csv.DictReader(fh))
    assert a["sweep_xi"] == "2.0"
    assert a["peak_tilt_rad"] == "0.1"
    assert b["sweep_xi"] == ""
    assert (b["status"], b["error"], b["reached"], b["d_trav_m"]) == ("failed", "boom", "", "")
    assert b["wall_time_s"] == "0.2500"  # a failed run still took time


def test_summary_json_is_strict_json_and_keeps_infinity() -> None:
    data = summary_json(_record())
    text = json.dumps(data, allow_nan=False)
    assert json.loads(text)["metrics"]["d_min_m"] == "inf"
    assert data["success"] is True
    assert summary_json(_record(reason="stuck"))["success"] is False


def test_extra_per_run_values_reach_the_store_and_both_runs_csv(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import dataclasses

    import iapf.batch.worker as worker
    from iapf.batch import RunSpec, RunStore, SerialFactory, run_batch
    from iapf.batch.export import export_batch
    from iapf.world.scenario import resolve_scenario

    real = worker.simulate

    def with_peaks(*args: object) -> object:
        result = real(*args)  # type: ignore[arg-type]
        peaks = (("peak_slip", math.inf), ("peak_tilt_rad", 0.25))
        return dataclasses.replace(result, record=dataclasses.replace(result.record, extras=peaks))

    monkeypatch.setattr(worker, "simulate", with_peaks)
    spec = RunSpec(resolve_scenario("EN3"), "iapf", "kinematic")
    with RunStore(tmp_path) as store:
        run_batch([spec], store, SerialFactory())
        (record,) = store.records()
        export_batch(store, [spec], tmp_path, None, figures=False)
    assert dict(record.extras) == {"peak_slip": math.inf, "peak_tilt_rad": 0.25}
    with (tmp_path / "runs.csv").open() as fh:
        (row,) = list(csv.DictReader(fh))
    assert (row["peak_tilt_rad"], row["peak_slip"]) == ("0.25", "inf")
    write_runs_csv(tmp_path / "eval.csv", [record])
    with (tmp_path / "eval.csv").open() as fh:
        header = next(csv.reader(fh))
    assert header == [*RUN_COLUMNS, "peak_slip", "peak_tilt_rad"]


def test_a_failed_run_did_not_arrive_and_has_no_numbers() -> None:
    failed = _record(status="failed", metrics=None, error="RuntimeError: boom")
    assert (failed.reached, failed.collided) == (False, False)
    assert math.isnan(failed.number("d_trav_m"))
    crashed = _record(reason="collision", metrics=_metrics(reached=False, collided=True))
    assert (crashed.reached, crashed.collided) == (False, True)
    assert crashed.number("steps") == 2000.0
    assert crashed.number("d_min_m") == math.inf  # a value, not a missing one
    assert math.isnan(crashed.number("planner"))  # a name is not a number
    assert math.isnan(crashed.number("no_such_extra"))


def test_a_failed_run_keeps_what_the_planner_saw() -> None:
    failed = _record(status="failed", metrics=None, error="boom", sensing="lidar")
    assert failed.value("sensing") == "lidar"
    assert failed.value("reason") is None  # a failed run ended with no reason


def test_a_result_reads_every_field_from_its_record() -> None:
    import numpy as np

    from iapf.sim.loop import Reason, RunResult, Trajectory

    zeros = np.zeros(2)
    samples = Trajectory(zeros, zeros, zeros, zeros, zeros, zeros, np.zeros((2, 0, 2)))
    record = _record(reason="stuck", extras=(("slip_peak_mps", 0.5), ("note", "x"), ("n", 3)))
    result = RunResult(record, samples)
    assert result.record is record
    assert (result.scenario, result.planner, result.plant) == ("S", "iapf", "kinematic")
    assert result.reason is Reason.STUCK
    assert not result.success
    assert (result.message, result.wall_time_s) == (record.message, 0.25)
    assert result.metrics is record.metrics
    assert result.extras == {"slip_peak_mps": 0.5, "n": 3.0}  # the numeric extras only
    with pytest.raises(ValueError, match="S/iapf/kinematic: the run failed"):
        RunResult(_record(status="failed", metrics=None), samples)
