"""iapf.provenance.manifest: what a result folder records about itself."""

from __future__ import annotations

import dataclasses
import hashlib
import importlib.metadata
import json
import platform
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from iapf import __version__
from iapf.core.hashing import sha256_json
from iapf.provenance import environment as manifest
from iapf.provenance.manifest import (
    ColumnTolerance,
    ManifestError,
    Tolerance,
    read_manifest,
    to_jsonable,
    write_manifest,
)

ROOT = Path(__file__).resolve().parents[1]
JOB = {"kind": "evaluate", "config": {"planners": ["iapf"]}}


def sha(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


@dataclasses.dataclass(frozen=True)
class Gains:
    k_rho: float = 1.0
    k_alpha: float = 3.0
    limits: tuple[float, float] = (0.5, 1.0)


@pytest.fixture
def out(tmp_path: Path) -> Path:
    folder = tmp_path / "out"
    (folder / "figures").mkdir(parents=True)
    (folder / "runs.csv").write_bytes(b"scenario,d_trav_m\nEN1,10.5\n")
    (folder / "figures" / "fig4.png").write_bytes(b"\x89PNG fake")
    return folder


def write(out: Path, **kw: object) -> dict[str, object]:
    args: dict[str, object] = {
        "job": JOB,
        "files": ["runs.csv", "figures/fig4.png"],
        "scenarios": {"en1": ROOT / "scenarios" / "en1.yaml"},
        "parameters": {"planner": "iapf"},
        "seeds": [1, 2],
    }
    args.update(kw)
    path = write_manifest(out, **args)  # type: ignore[arg-type]
    assert path == out / "manifest.json"
    data: dict[str, object] = json.loads(path.read_text(encoding="utf-8"))
    return data


def test_records_versions_platform_job_and_seeds(out: Path) -> None:
    data = write(out)
    assert data["schema_version"] == 2
    assert data["iapf_version"] == __version__
    assert data["python"] == platform.python_version()
    packages = data["packages"]
    assert isinstance(packages, dict)
    assert packages["numpy"] == np.__version__
    assert packages["pybullet"] == importlib.metadata.version("pybullet")
    assert data["platform"]["machine"] == platform.machine()  # type: ignore[index]
    assert data["job"] == JOB
    assert "command" not in data
    assert data["seeds"] == [1, 2]


def test_records_the_sha256_of_the_code_that_ran(out: Path) -> None:
    data = write(out)
    assert data["source_sha256"] == manifest.source_sha256()
    assert re.fullmatch(r"[0-9a-f]{64}", str(data["source_sha256"]))
    assert read_manifest(out).environment()["source sha256"] == data["source_sha256"]


def test_hashes_the_files_the_job_wrote_and_no_other(out: Path) -> None:
    (out / "notes.txt").write_text("left here by someone else", encoding="utf-8")
    data = write(out)
    assert data["files"] == {
        "figures/fig4.png": {"sha256": sha(b"\x89PNG fake"), "size": 9},
        "runs.csv": {"sha256": sha(b"scenario,d_trav_m\nEN1,10.5\n"), "size": 27},
    }
    # Writing again over an existing manifest hashes the same files.
    assert write(out)["files"] == data["files"]


@pytest.mark.parametrize("rel", ["../outside.csv", "/etc/hostname", "missing.csv", "figures"])
def test_a_listed_file_must_be_a_file_inside_the_folder(out: Path, rel: str) -> None:
    (out.parent / "outside.csv").write_text("x", encoding="utf-8")
    with pytest.raises(ManifestError, match="not a file inside the folder"):
        write(out, files=["runs.csv", rel])


def test_scenarios_by_path_or_content(out: Path, tmp_path: Path) -> None:
    en1 = ROOT / "scenarios" / "en1.yaml"
    data = write(
        out,
        scenarios={
            "path": en1,
            "path_str": str(en1),
            "text": "start: {x: 0, y: 0}\n",
            "raw": b"goal: {x: 1, y: 1}\n",
        },
    )
    records = data["scenarios"]
    assert records == {
        "path": {"sha256": sha(en1.read_bytes()), "source": en1.as_posix()},
        "path_str": {"sha256": sha(en1.read_bytes()), "source": en1.as_posix()},
        "raw": {"sha256": sha(b"goal: {x: 1, y: 1}\n"), "source": None},
        "text": {"sha256": sha(b"start: {x: 0, y: 0}\n"), "source": None},
    }
    with pytest.raises(ManifestError, match=r"missing\.yaml"):
        write(out, scenarios={"gone": tmp_path / "missing.yaml"})


def test_parameters_are_canonical_json_with_a_stable_hash(out: Path) -> None:
    params = {"gains": Gains(), "path": Path("a/b"), "n": np.int64(2), "x": float("inf")}
    data = write(out, parameters=params)
    assert data["parameters"] == {
        "gains": {"k_rho": 1.0, "k_alpha": 3.0, "limits": [0.5, 1.0]},
        "path": "a/b",
        "n": 2,
        "x": "inf",
    }
    assert write(out, parameters={"y": float("nan")})["parameters"] == {"y": None}
    reordered = write(out, parameters=dict(reversed(list(params.items()))))
    assert reordered["parameters_sha256"] == data["parameters_sha256"]
    assert data["parameters_sha256"] == sha256_json(data["parameters"])
    other = write(out, parameters={**params, "n": 3})
    assert other["parameters_sha256"] != data["parameters_sha256"]


def test_unrepresentable_parameter_is_a_clear_error(out: Path) -> None:
    with pytest.raises(ManifestError, match=r"parameters\.planner: object has no JSON form"):
        write(out, parameters={"planner": object()})
    with pytest.raises(ManifestError, match="not an integer"):
        write(out, seeds=[1.5])


def test_pydantic_models_and_dataclasses_serialise() -> None:
    from iapf.world.settings import SimulationParams

    value = to_jsonable({"sim": SimulationParams()})
    assert value["sim"]["dt"] == SimulationParams().dt


def test_git_commit_of_the_checkout() -> None:
    if shutil.which("git") is None:
        pytest.skip("git is not installed (as in the image)")
    commit, dirty = manifest.git_state()
    top = subprocess.run(
        ["git", "rev-parse", "HEAD"], cwd=ROOT, capture_output=True, text=True, check=False
    )
    if top.returncode != 0 or Path(manifest.__file__).resolve().parents[2] != ROOT:
        pytest.skip("not running from a git checkout of the package")
    assert commit == top.stdout.strip()
    assert isinstance(dirty, bool)


def test_git_commit_falls_back_to_the_environment_then_null(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.setattr(manifest, "_git", lambda cwd, *args: None)
    monkeypatch.setenv("IAPF_GIT_COMMIT", "abc123")
    assert manifest.git_state() == ("abc123", None)
    monkeypatch.delenv("IAPF_GIT_COMMIT")
    assert manifest.git_state() == (None, None)


def test_git_missing_never_fails(monkeypatch: pytest.MonkeyPatch, out: Path) -> None:
    monkeypatch.setenv("PATH", "/nonexistent")
    monkeypatch.delenv("IAPF_GIT_COMMIT", raising=False)
    assert manifest.git_state() == (None, None)
    assert write(out)["git_commit"] is None


def test_does_not_import_pybullet(tmp_path: Path) -> None:
    code = (
        "import sys; from pathlib import Path; "
        "from iapf.provenance.manifest import write_manifest; "
        f"write_manifest(Path({str(tmp_path)!r}), job={JOB!r}, files=[], "
        "scenarios={}, parameters={}, seeds=[]); "
        "assert 'pybullet' not in sys.modules, 'pybullet imported'"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=False)
    assert done.returncode == 0, done.stderr
    assert done.stdout == ""


def test_prints_nothing(out: Path, capsys: pytest.CaptureFixture[str]) -> None:
    write(out)
    read_manifest(out)
    assert capsys.readouterr() == ("", "")


def test_round_trip(out: Path) -> None:
    write(out, tolerance={"abs": 1e-9, "columns": {"d_min_m": {"rel": 1e-6}}})
    loaded = read_manifest(out)
    assert loaded.job == JOB
    assert loaded.seeds == (1, 2)
    assert loaded.files["runs.csv"].size == 27
    assert loaded.tolerance.default == ColumnTolerance(abs=1e-9)
    assert loaded.tolerance.for_column("d_min_m") == ColumnTolerance(rel=1e-6)
    assert loaded.tolerance.volatile_columns == ("wall_time_s", "worker", "finished_at")
    assert read_manifest(out / "manifest.json") == loaded


def test_default_tolerance_is_exact_with_machine_columns_volatile(out: Path) -> None:
    data = write(out)
    assert data["tolerance"] == {
        "default": {"abs": 0.0, "rel": 0.0},
        "columns": {},
        "volatile_columns": ["wall_time_s", "worker", "finished_at"],
        "volatile_files": [],
    }


@pytest.mark.parametrize(
    ("tolerance", "message"),
    [
        ({"atol": 1}, "unknown key"),
        ({"abs": -1}, "finite number >= 0"),
        ({"abs": "1"}, "must be a number"),
        ({"default": {"abs": 1}, "rel": 1}, "not both"),
        ({"volatile_columns": "wall_time_s"}, "list of strings"),
        ({"columns": {"x": 1}}, "mapping"),
    ],
)
def test_bad_tolerance(out: Path, tolerance: dict[str, object], message: str) -> None:
    with pytest.raises(ManifestError, match=message):
        write(out, tolerance=tolerance)


def test_tolerance_rule() -> None:
    tol = ColumnTolerance(abs=1e-3, rel=1e-2)
    assert tol.allows(100.0, 100.9)
    assert not tol.allows(100.0, 101.2)
    assert tol.allows(float("nan"), float("nan"))
    assert not tol.allows(float("nan"), 1.0)
    assert tol.allows(float("inf"), float("inf"))
    assert not tol.allows(float("inf"), 1e300)
    assert Tolerance(volatile_files=("store/*.sqlite",)).is_volatile_file("store/runs.sqlite")


def test_missing_output_folder(tmp_path: Path) -> None:
    with pytest.raises(ManifestError, match="does not exist"):
        write(tmp_path / "nope")


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (lambda d: d.pop("job"), "'job' is missing"),
        (lambda d: d.update(job={"kind": "run"}), "exactly 'kind'"),
        (lambda d: d.update(job={"kind": "run", "config": {}, "argv": ["--o", "x"]}), "exactly"),
        (lambda d: d.update(files={"../x": {"sha256": "0", "size": 1}}), "not a path inside"),
        (lambda d: d.update(seeds=["1"]), "'seeds'"),
        (lambda d: d.update(schema_version=9), "schema_version 9"),
        (lambda d: d.update(files={"a": {"sha256": 1}}), "files.a"),
        (lambda d: d.update(git_commit=5), "'git_commit' must be str or null"),
        (lambda d: d.update(tolerance={"bogus": 1}), "tolerance"),
    ],
)
def test_malformed_manifest_names_file_and_field(out: Path, edit: object, message: str) -> None:
    data = write(out)
    edit(data)  # type: ignore[operator]
    (out / "manifest.json").write_text(json.dumps(data), encoding="utf-8")
    with pytest.raises(ManifestError, match=message) as info:
        read_manifest(out)
    assert "manifest.json" in str(info.value)


def test_missing_or_broken_manifest(tmp_path: Path) -> None:
    with pytest.raises(ManifestError, match="no manifest"):
        read_manifest(tmp_path)
    (tmp_path / "manifest.json").write_text("{not json", encoding="utf-8")
    with pytest.raises(ManifestError, match="not a readable JSON manifest"):
        read_manifest(tmp_path)
    (tmp_path / "manifest.json").write_text("[1, 2]", encoding="utf-8")
    with pytest.raises(ManifestError, match="JSON object"):
        read_manifest(tmp_path)


def test_scenario_content_longer_than_a_path_is_hashed_as_content() -> None:
    from iapf.provenance.manifest import _scenario_record

    record = _scenario_record("long", "x" * 5000)  # no newline, too long for a file name
    assert record.source is None
    assert _scenario_record("long", "x" * 5000).sha256 == record.sha256
    assert _scenario_record("long", "x" * 4999 + "y").sha256 != record.sha256
