"""Output folders: checked before any work, never mixed, cleared only of listed files."""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest

from iapf.cli import main
from iapf.provenance.manifest import ManifestError, write_manifest
from iapf.provenance.outdir import OutputError, check_out, prepare_out

JOB_A = {"kind": "run", "config": {"scenario": "EN1"}}
JOB_B = {"kind": "run", "config": {"scenario": "EN3"}}


def _output(folder: Path, job: dict[str, object], files: dict[str, str]) -> Path:
    for rel, text in files.items():
        (folder / rel).parent.mkdir(parents=True, exist_ok=True)
        (folder / rel).write_text(text, encoding="utf-8")
    write_manifest(folder, job=job, files=list(files), scenarios={}, parameters={}, seeds=[])
    return folder


def test_check_out_refuses_a_file_a_path_under_a_file_and_creates_the_leaf(
    tmp_path: Path,
) -> None:
    file = tmp_path / "file"
    file.write_text("x", encoding="utf-8")
    with pytest.raises(OutputError, match="exists and is not a folder"):
        check_out(file)
    with pytest.raises(OutputError, match="which is a file"):
        check_out(file / "sub" / "out")
    assert check_out(tmp_path / "new").is_dir()
    with pytest.raises(OutputError, match="does not exist"):  # only the leaf is created
        check_out(tmp_path / "missing" / "deep")
    assert not (tmp_path / "missing").exists()


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes through permissions")
def test_check_out_refuses_an_unwritable_folder(tmp_path: Path) -> None:
    locked = tmp_path / "locked"
    locked.mkdir(mode=0o500)
    with pytest.raises(OutputError, match="cannot write there"):
        check_out(locked / "out")


def test_same_job_again_replaces_its_files_and_keeps_the_store(tmp_path: Path) -> None:
    out = _output(tmp_path / "o", JOB_A, {"a.csv": "1", "store/x.npz": "2"})
    (out / "foreign.txt").write_text("not ours", encoding="utf-8")
    removed = prepare_out(out, JOB_A, store_file=lambda rel: rel.startswith("store/"))
    assert removed == ["a.csv"]
    assert (out / "store" / "x.npz").is_file()
    assert (out / "foreign.txt").is_file()
    assert not (out / "manifest.json").exists()


def test_another_job_is_refused_without_force_and_only_listed_files_go_with_it(
    tmp_path: Path,
) -> None:
    out = _output(tmp_path / "o", JOB_A, {"a.csv": "1", "figures/f.png": "2"})
    (out / "figures" / "mine.png").write_text("mine", encoding="utf-8")
    with pytest.raises(OutputError, match="another run job"):
        prepare_out(out, JOB_B)
    assert (out / "a.csv").is_file()
    assert sorted(prepare_out(out, JOB_B, force=True)) == ["a.csv", "figures/f.png"]
    assert sorted(p.name for p in out.rglob("*")) == ["figures", "mine.png"]


def test_a_folder_with_files_and_no_manifest_is_never_touched(tmp_path: Path) -> None:
    out = tmp_path / "o"
    out.mkdir()
    (out / "thesis.tex").write_text("years of work", encoding="utf-8")
    for force in (False, True):
        with pytest.raises(OutputError, match="not an iapf output folder"):
            prepare_out(out, JOB_A, force=force)
    assert (out / "thesis.tex").read_text(encoding="utf-8") == "years of work"
    (out / "runs.sqlite").write_text("", encoding="utf-8")  # an interrupted job's store
    assert prepare_out(out, JOB_A, store_marker="runs.sqlite") == []


def test_a_symlink_listed_in_a_manifest_is_removed_not_its_target(tmp_path: Path) -> None:
    target = tmp_path / "precious.txt"
    target.write_text("keep", encoding="utf-8")
    out = _output(tmp_path / "o", JOB_A, {"a.csv": "1"})
    (out / "link.txt").symlink_to(target)
    data = json.loads((out / "manifest.json").read_text(encoding="utf-8"))
    data["files"]["link.txt"] = {"sha256": "0" * 64, "size": 4}
    (out / "manifest.json").write_text(json.dumps(data), encoding="utf-8")
    prepare_out(out, JOB_B, force=True)
    assert target.read_text(encoding="utf-8") == "keep"


def test_a_malformed_previous_manifest_is_refused(tmp_path: Path) -> None:
    out = tmp_path / "o"
    out.mkdir()
    (out / "manifest.json").write_text("{", encoding="utf-8")
    with pytest.raises(ManifestError, match="not a readable JSON manifest"):
        prepare_out(out, JOB_A, force=True)


@pytest.mark.parametrize("command", ["run", "evaluate", "batch"])
def test_bad_out_exits_2_before_any_run(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], command: str
) -> None:
    file = tmp_path / "file"
    file.write_text("x", encoding="utf-8")
    argv = {
        "run": ["run", "EN1"],
        "evaluate": ["evaluate", "--plants", "kinematic", "--workers", "0"],
        "batch": ["batch", "--random", "1", "--plants", "kinematic", "--workers", "0"],
    }[command]
    for out in (file, file / "under"):
        assert main([*argv, "--out", str(out)]) == 2
        err = capsys.readouterr().err
        assert err.startswith("iapf: error: --out")
        assert err.count("\n") == 1
    assert file.read_text(encoding="utf-8") == "x"


def test_run_writes_a_manifest_and_refuses_another_runs_folder(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "o"
    assert main(["run", "EN1", "--out", str(out)]) == 0
    manifest = json.loads((out / "manifest.json").read_text(encoding="utf-8"))
    assert manifest["job"] == {
        "kind": "run",
        "config": {
            "scenario": "EN1",
            "planner": "iapf",
            "plant": "kinematic",
            "animate": False,
            "sensing": None,
        },
    }
    assert sorted(manifest["files"]) == ["summary.json", "trajectory.csv"]
    assert main(["run", "EN1", "--out", str(out)]) == 0  # the same run again: fine
    capsys.readouterr()
    assert main(["run", "EN1", "--planner", "tapf", "--out", str(out)]) == 2
    assert "pass --force" in capsys.readouterr().err
    assert main(["run", "EN1", "--planner", "tapf", "--out", str(out), "--force"]) == 0


def test_a_folder_that_refuses_writes_is_reported_in_one_line(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import iapf.provenance.outdir as outdir

    def refuse(*args: object, **kwargs: object) -> None:
        raise PermissionError(13, "Permission denied")

    monkeypatch.setattr(outdir.tempfile, "TemporaryFile", refuse)
    with pytest.raises(OutputError, match="cannot write there \\(Permission denied\\)"):
        check_out(tmp_path / "o")
