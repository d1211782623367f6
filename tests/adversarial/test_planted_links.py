"""A link planted at any output name never carries a write outside ``--out`` (issue 20, item 1).

Each case runs a job once through the real command line, plants a link at one of its
output names (a file elsewhere, or a folder elsewhere for ``trajectories/`` and
``figures/``), runs the same command again, and checks that the file or folder
elsewhere is untouched: the write is refused in one line (exit 2) or the link is
replaced by a real file inside ``--out``, never followed.
"""

from __future__ import annotations

import shutil
import subprocess
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest
from clirun import iapf

from iapf.core.outfile import UnsafeOutputError, open_output, output_dir, write_output

BATCH = ["batch", "--random", "1", "--plants", "kinematic", "--planners", "iapf"]
BATCH += ["--workers", "0", "--quiet"]
RUN = ["run", "EN1", "--planner", "iapf"]
VICTIM_TEXT = "not yours to write\n"


@pytest.fixture(scope="module")
def first(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """One batch and one run folder, made once."""
    root = tmp_path_factory.mktemp("first")
    with ThreadPoolExecutor(2) as pool:
        done = list(
            pool.map(iapf, [[*BATCH, "--out", str(root / "B")], [*RUN, "--out", str(root / "R")]])
        )
    for d in done:
        assert d.returncode == 0, d.stderr
    return {"batch": root / "B", "run": root / "R"}


FILE_CASES = [
    ("batch", "index.html"),
    ("batch", "runs.csv"),
    ("batch", "summary.csv"),
    ("batch", "manifest.json"),
    ("batch", "manifest.json.tmp"),
    ("batch", "store.lock"),
    ("batch", "runs.sqlite"),
    ("batch", "runs.sqlite-wal"),
    ("batch", "figures/success_vs_obstacles.png"),
    ("run", "trajectory.csv"),
    ("run", "summary.json"),
    ("run", "manifest.json"),
]
FOLDER_CASES = [("batch", "trajectories"), ("batch", "figures")]


def _again(job: str, out: Path) -> subprocess.CompletedProcess[str]:
    return iapf([*(BATCH if job == "batch" else RUN), "--out", str(out)])


def _refused_or_replaced(
    done: subprocess.CompletedProcess[str], link: Path, *, written: bool = True
) -> None:
    assert "Traceback" not in done.stderr
    if done.returncode == 2:
        lines = [ln for ln in done.stderr.splitlines() if ln.strip()]
        assert len(lines) == 1, done.stderr
        assert str(link) in lines[0], done.stderr
    else:
        assert done.returncode == 0, done.stderr
        if written:  # a name the job writes now holds the job's file, not a link
            assert not link.is_symlink()


@pytest.mark.slow
@pytest.mark.parametrize(("job", "name"), FILE_CASES)
def test_a_link_at_an_output_file_is_never_followed(
    first: dict[str, Path], tmp_path: Path, job: str, name: str
) -> None:
    out = tmp_path / "out"
    shutil.copytree(first[job], out, symlinks=True)
    victim = tmp_path / "victim.txt"
    victim.write_text(VICTIM_TEXT, encoding="utf-8")
    link = out / name
    link.unlink(missing_ok=True)
    link.symlink_to(victim)
    done = _again(job, out)
    assert victim.read_text(encoding="utf-8") == VICTIM_TEXT
    _refused_or_replaced(done, link, written=not name.endswith(".tmp"))


@pytest.mark.slow
@pytest.mark.parametrize(("job", "name"), FOLDER_CASES)
def test_a_link_at_an_output_folder_is_never_followed(
    first: dict[str, Path], tmp_path: Path, job: str, name: str
) -> None:
    out = tmp_path / "out"
    shutil.copytree(first[job], out, symlinks=True)
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    shutil.rmtree(out / name)
    (out / name).symlink_to(elsewhere, target_is_directory=True)
    # the store forgets the run, so the batch must write its trajectory and figure again
    for db in ("runs.sqlite", "runs.sqlite-wal", "runs.sqlite-shm"):
        (out / db).unlink(missing_ok=True)
    done = _again(job, out)
    assert list(elsewhere.iterdir()) == []
    _refused_or_replaced(done, out / name, written=False)


def test_the_writer_replaces_a_link_at_its_name(tmp_path: Path) -> None:
    victim = tmp_path / "victim"
    victim.write_text(VICTIM_TEXT, encoding="utf-8")
    out = tmp_path / "out"
    out.mkdir()
    (out / "page.html").symlink_to(victim)
    write_output(out / "page.html", "ours")
    assert victim.read_text(encoding="utf-8") == VICTIM_TEXT
    assert not (out / "page.html").is_symlink()
    assert (out / "page.html").read_text(encoding="utf-8") == "ours"


def test_the_writer_refuses_a_linked_folder_below_its_root(tmp_path: Path) -> None:
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    out = tmp_path / "out"
    out.mkdir()
    (out / "figures").symlink_to(elsewhere, target_is_directory=True)
    with pytest.raises(UnsafeOutputError, match="figures: is a link"):
        write_output(out / "figures" / "a.png", b"x", root=out)
    with pytest.raises(UnsafeOutputError, match="figures: is a link"):
        output_dir(out, "figures")
    assert list(elsewhere.iterdir()) == []
    # and a real folder passes: the check is not a refusal of everything
    write_output(out / "tables" / "a.md", "x", root=out)
    assert (out / "tables" / "a.md").read_text(encoding="utf-8") == "x"


def test_a_failed_write_keeps_the_old_file_and_leaves_no_temporary(tmp_path: Path) -> None:
    (tmp_path / "runs.csv").write_text("old", encoding="utf-8")

    def half_written() -> None:
        with open_output(tmp_path / "runs.csv") as handle:
            handle.write("half a table")
            raise RuntimeError("disk full")

    with pytest.raises(RuntimeError):
        half_written()
    assert (tmp_path / "runs.csv").read_text(encoding="utf-8") == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["runs.csv"]


def test_the_writer_refuses_names_outside_its_root(tmp_path: Path) -> None:
    with pytest.raises(UnsafeOutputError, match="outside"):
        write_output(tmp_path.parent / "x", "x", root=tmp_path)
    with pytest.raises(UnsafeOutputError, match="not a file name"):
        write_output(tmp_path / ".." / "x", "x", root=tmp_path)
