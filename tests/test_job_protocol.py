"""The job protocol: every job's subcommand is built, run and ended by one adapter."""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any

import pytest
from pydantic import BaseModel, ConfigDict, Field

from iapf.cli import main
from iapf.cli._job import add_options, config_from_args
from iapf.cli._parser import Parser
from iapf.core.errors import IapfError
from iapf.jobs.catalog import JOBS
from iapf.jobs.config import (
    BarnConfig,
    BatchConfig,
    EnvelopeConfig,
    EvaluateConfig,
    JobConfigError,
    RunConfig,
    StudyJobConfig,
)
from iapf.jobs.protocol import Job, Launch, Option, Progress


def _argv(name: str, tmp_path: Path) -> list[str]:
    """The fewest arguments ``iapf NAME`` runs with, into ``tmp_path / "out"``."""
    out = str(tmp_path / "out")
    first = {"run": ["EN1"], "barn": [str(tmp_path)]}.get(name, [])
    return [name, *first, "--out", out]


def _replaced(monkeypatch: pytest.MonkeyPatch, name: str, raised: BaseException) -> list[Any]:
    """Make job ``name`` raise ``raised`` when run; the (config, launch) it was given."""
    seen: list[Any] = []

    def run(config: BaseModel, launch: Launch, progress: Progress) -> None:
        seen.append((config, launch))
        raise raised

    monkeypatch.setitem(JOBS, name, dataclasses.replace(JOBS[name], run=run))  # type: ignore[index]
    return seen


def test_every_subcommand_of_a_job_is_that_job() -> None:
    assert set(JOBS) == {"run", "evaluate", "batch", "study", "envelope", "barn"}


@pytest.mark.parametrize("name", sorted(JOBS))
def test_ctrl_c_in_any_job_exits_130_with_one_line(
    name: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    seen = _replaced(monkeypatch, name, KeyboardInterrupt())
    assert main(_argv(name, tmp_path)) == 130
    config, launch = seen[0]
    assert isinstance(config, JOBS[name].config)
    assert launch.out == tmp_path / "out"
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1
    if JOBS[name].resumable:
        assert err[0] == (
            f"interrupted: finished runs are stored in {tmp_path / 'out'}; "
            "run the same command again to resume"
        )
    else:
        assert err[0] == "iapf: interrupted"


@pytest.mark.parametrize("name", sorted(JOBS))
def test_an_error_in_any_job_exits_2_with_one_line(
    name: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    _replaced(monkeypatch, name, IapfError("scene.yaml: goal: outside the world"))
    assert main(_argv(name, tmp_path)) == 2
    captured = capsys.readouterr()
    assert captured.err.strip().splitlines() == ["iapf: error: scene.yaml: goal: outside the world"]
    assert captured.out == ""


@pytest.mark.parametrize(
    ("name", "expected"),
    [
        ("run", RunConfig(scenario="EN1")),
        ("evaluate", EvaluateConfig()),
        ("batch", BatchConfig()),
        ("study", StudyJobConfig()),
        ("envelope", EnvelopeConfig()),
        ("barn", None),  # its folder is an argument; --animate defaults to 3 on the command line
    ],
)
def test_a_command_without_options_runs_its_configurations_defaults(
    name: str, expected: BaseModel | None, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    seen = _replaced(monkeypatch, name, KeyboardInterrupt())
    main(_argv(name, tmp_path))
    if expected is None:
        expected = BarnConfig(folder=str(tmp_path), animate=3)
    assert seen[0][0] == expected


class _Toy(BaseModel):
    """A job configuration declaring its fields only."""

    model_config = ConfigDict(frozen=True, extra="forbid")
    seed: int = Field(7, ge=0, description="seed of the toy scenes")
    rate: float = Field(0.5, description="how fast the toy goes")
    names: tuple[str, ...] = Field(("a", "b"), description="which toys")
    loud: bool = Field(False, description="say more")
    label: str | None = Field(None, description="what to call it")


def _toy_job() -> Job[_Toy, None]:
    fields = ("seed", "rate", "names", "loud", "label")
    return Job(
        name="toy",
        help="a toy job",
        config=_Toy,
        options=lambda: tuple(Option(f"--{f}", field=f) for f in fields),
        run=lambda config, launch, progress: None,
    )


def _toy_parser() -> Parser:
    parser = Parser(prog="iapf toy")
    add_options(parser, _toy_job())
    return parser


def test_a_job_declared_with_a_config_gets_its_options_from_the_fields() -> None:
    parser = _toy_parser()
    assert config_from_args(_toy_job(), parser.parse_args([])) == _Toy()
    argv = ["--seed", "3", "--rate", "2", "--names", "x, y", "--loud", "--label", "z"]
    config = config_from_args(_toy_job(), parser.parse_args(argv))
    assert config == _Toy(seed=3, rate=2.0, names=("x", "y"), loud=True, label="z")
    text = " ".join(parser.format_help().split())
    assert "--seed SEED seed of the toy scenes (default: 7)" in text
    assert "--loud say more" in text


def test_a_bad_option_value_is_refused_by_the_field_naming_it() -> None:
    args = _toy_parser().parse_args(["--seed", "-1"])
    with pytest.raises(JobConfigError, match=r"^seed: Input should be greater than or equal to 0$"):
        config_from_args(_toy_job(), args)
    with pytest.raises(SystemExit):  # not a number: refused by the parser (exit status 2)
        _toy_parser().parse_args(["--rate", "fast"])
