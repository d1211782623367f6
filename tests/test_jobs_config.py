"""Job configurations: validated, frozen, closed to unknown keys; recorded and read back."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

from iapf.cli import main
from iapf.core.hashing import canonical_json, safe_stem, slug
from iapf.jobs.config import (
    BatchConfig,
    EvaluateConfig,
    JobConfigError,
    RunConfig,
    job_record,
    make_config,
    parse_job,
)
from iapf.jobs.reproduce import default_out


@pytest.mark.parametrize(
    "config",
    [
        RunConfig(scenario="EN3", planner="tapf"),
        EvaluateConfig(planners=("iapf",), figures=False),
        BatchConfig(random=3, seed=2, sweep=("xi=1,2",), scene={"min_gap": 0.7}),  # type: ignore[arg-type]
    ],
)
def test_a_recorded_config_reads_back_equal(config: RunConfig) -> None:
    record = json.loads(json.dumps(job_record(config)))
    assert parse_job(record) == config


@pytest.mark.parametrize(
    ("kind", "data", "message"),
    [
        ("run", {"scenario": "EN1", "scheduler": "tcp://h:1"}, "scheduler: unknown key"),
        ("run", {}, "scenario: Field required"),
        ("run", {"scenario": "EN1", "planner": "apf"}, "unknown planner 'apf'"),
        ("evaluate", {"plants": []}, "give at least one plant"),
        ("evaluate", {"workers": 4}, "workers: unknown key"),
        ("batch", {"random": -1}, "random: Input should be greater than or equal to 0"),
        ("batch", {"scene": {"min_gap": math.inf}}, "scene.min_gap"),
        ("batch", {"scene": {"colour": 1}}, "scene.colour: unknown key"),
        ("reproduce", {}, "unknown job kind 'reproduce'"),
    ],
)
def test_bad_configs_are_refused_in_one_line(
    kind: str, data: dict[str, object], message: str
) -> None:
    with pytest.raises(JobConfigError, match=message) as info:
        make_config(kind, data)
    assert "\n" not in str(info.value)


@pytest.mark.parametrize(
    "record",
    [{"kind": "run"}, {"kind": "run", "config": {}, "argv": []}, {"kind": 1, "config": {}}, []],
)
def test_a_malformed_job_record_is_refused(record: object) -> None:
    with pytest.raises(JobConfigError):
        parse_job(record)


def test_canonical_json_and_safe_names() -> None:
    assert canonical_json({"b": 1, "a": [1.5, "é"]}) == '{"a":[1.5,"\\u00e9"],"b":1}'
    with pytest.raises(ValueError, match="Out of range float"):
        canonical_json({"x": math.nan})
    assert slug("../../etc/passwd") == "etc_passwd"
    assert slug("...") == "unnamed"
    assert safe_stem("EN1", "ab" * 32) == "EN1-abababab"
    assert safe_stem("x", "0" * 64) != safe_stem("x", "1" * 64)


def test_run_then_reproduce_through_the_library(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "A"
    assert main(["run", "EN3", "--planner", "tapf", "--out", str(out)]) == 0
    capsys.readouterr()
    assert main(["reproduce", str(out)]) == 0
    text = capsys.readouterr().out
    assert "re-ran: the recorded run job" in text
    assert "1 identical, 1 identical except volatile: reproduced" in text
    (default_out(out) / "trajectory.csv").write_text("t_s\n0\n", encoding="utf-8")
    assert main(["reproduce", str(out), "--compare-only"]) == 1  # it can say no


@pytest.mark.slow
def test_batch_then_reproduce_through_the_library(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "B"
    argv = ["batch", "--random", "2", "--seed", "3", "--time-limit", "4", "--workers", "0"]
    assert main([*argv, "--plants", "kinematic", "--no-figures", "--out", str(out)]) == 0
    capsys.readouterr()
    assert main(["reproduce", str(out)]) == 0
    text = capsys.readouterr().out
    assert "re-ran: the recorded batch job" in text
    assert "NOT reproduced" not in text
    assert "runs.csv" in text


def test_sensing_is_a_list_on_batch_and_study_and_one_value_on_envelope() -> None:
    from iapf.jobs.config import JobConfigError, make_config

    study = make_config("study", {"sensing": ["truth", "lidar"]})
    assert study.sensing == ("truth", "lidar")  # type: ignore[union-attr]
    assert make_config("batch", {}).sensing == ("truth",)  # type: ignore[union-attr]
    assert make_config("envelope", {"sensing": "lidar"}).sensing == "lidar"  # type: ignore[union-attr]
    for kind, bad in (("study", ["lidar", "lidar"]), ("batch", ["sonar"]), ("batch", [])):
        with pytest.raises(JobConfigError, match="sensing"):
            make_config(kind, {"sensing": bad})
    with pytest.raises(JobConfigError, match="sensing"):
        make_config("envelope", {"sensing": ["truth", "lidar"]})
