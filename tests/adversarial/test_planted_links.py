"""A link planted at any output name never carries a write outside ``--out``.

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


def _planted_file(source: Path, tmp_path: Path, pattern: str) -> tuple[Path, Path, Path]:
    """A copy of the output folder ``source`` with a link to a file elsewhere at its first
    name matching ``pattern`` (or at ``pattern`` itself when none does yet); returns the
    copy, the link and the file elsewhere."""
    out = tmp_path / "out"
    shutil.copytree(source, out, symlinks=True)
    victim = tmp_path / "victim.txt"
    victim.write_text(VICTIM_TEXT, encoding="utf-8")
    link = next(iter(sorted(out.glob(pattern))), out / pattern)
    link.unlink(missing_ok=True)
    link.symlink_to(victim)
    return out, link, victim


def _planted_folder(source: Path, tmp_path: Path, name: str) -> tuple[Path, Path]:
    """A copy of ``source`` whose folder ``name`` is a link to an empty folder elsewhere;
    returns the copy and the folder elsewhere."""
    out = tmp_path / "out"
    shutil.copytree(source, out, symlinks=True)
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    shutil.rmtree(out / name)
    (out / name).symlink_to(elsewhere, target_is_directory=True)
    return out, elsewhere


@pytest.mark.slow
@pytest.mark.parametrize(("job", "name"), FILE_CASES)
def test_a_link_at_an_output_file_is_never_followed(
    first: dict[str, Path], tmp_path: Path, job: str, name: str
) -> None:
    out, link, victim = _planted_file(first[job], tmp_path, name)
    done = _again(job, out)
    assert victim.read_text(encoding="utf-8") == VICTIM_TEXT
    _refused_or_replaced(done, link, written=not name.endswith(".tmp"))


@pytest.mark.slow
@pytest.mark.parametrize(("job", "name"), FOLDER_CASES)
def test_a_link_at_an_output_folder_is_never_followed(
    first: dict[str, Path], tmp_path: Path, job: str, name: str
) -> None:
    out, elsewhere = _planted_folder(first[job], tmp_path, name)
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


# -- every other job's writers: evaluate, study, envelope, barn ------------------------------

BARN_DATA = Path(__file__).resolve().parents[2] / "sim_assets" / "barn"
EN1 = Path(__file__).resolve().parents[2] / "scenarios" / "en1.yaml"
JOBS = {
    "evaluate": [
        *("evaluate", "--scenario", str(EN1), "--planners", "iapf", "--plants"),
        *("kinematic,bullet", "--workers", "0", "--quiet", "--animate"),
    ],
    "study": [
        *("study", "--planners", "iapf", "--plants", "kinematic", "--scenes-per-count", "1"),
        *("--max-obstacles", "1", "--workers", "0", "--quiet"),
    ],
    "envelope": [
        *("envelope", "--envs", "EN1", "--planners", "iapf", "--axes", "wheel_friction"),
        *("--workers", "0", "--quiet"),
    ],
    "barn": [
        *("barn", str(BARN_DATA), "--worlds", "0", "--planners", "iapf", "--plants"),
        *("kinematic", "--animate", "0", "--workers", "0", "--quiet"),
    ],
}


@pytest.fixture(scope="module")
def first_jobs(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """One output folder of each job, made once."""
    pytest.importorskip("pybullet")
    root = tmp_path_factory.mktemp("jobs")
    with ThreadPoolExecutor(2) as pool:
        done = list(pool.map(iapf, [[*args, "--out", str(root / j)] for j, args in JOBS.items()]))
    for d in done:
        assert d.returncode == 0, d.stderr
    return {job: root / job for job in JOBS}


#: (job, a glob of the output name inside --out): each name the job writes.
JOB_FILE_CASES = [
    ("evaluate", "table2.md"),
    ("evaluate", "ideal_vs_physics.md"),
    ("evaluate", "figures/figure4.png"),
    ("evaluate", "figures/overlay_*_bullet.png"),
    ("evaluate", "figures/field_*.png"),
    ("evaluate", "animations/*.gif"),
    ("evaluate", "animations/*.mp4"),
    ("study", "study.csv"),
    ("study", "study_by_count.csv"),
    ("study", "study.md"),
    ("study", "success_vs_obstacles.png"),
    ("envelope", "envelope.csv"),
    ("envelope", "envelope.md"),
    ("envelope", "envelope_*.png"),
    ("barn", "barn.md"),
    ("barn", "barn_runs.csv"),
    ("barn", "barn_summary.csv"),
    ("barn", "barn_worlds.csv"),
    ("barn", "figures/barn_score_vs_clearance.png"),
]
JOB_FOLDER_CASES = [("evaluate", "figures"), ("evaluate", "animations"), ("barn", "figures")]


def _job_again(job: str, out: Path) -> subprocess.CompletedProcess[str]:
    return iapf([*JOBS[job], "--out", str(out)])


@pytest.mark.slow
@pytest.mark.physics
@pytest.mark.parametrize(("job", "pattern"), JOB_FILE_CASES)
def test_a_link_at_a_job_output_file_is_never_followed(
    first_jobs: dict[str, Path], tmp_path: Path, job: str, pattern: str
) -> None:
    assert list(first_jobs[job].glob(pattern)), f"{job} wrote no {pattern}"
    out, link, victim = _planted_file(first_jobs[job], tmp_path, pattern)
    done = _job_again(job, out)
    assert victim.read_text(encoding="utf-8") == VICTIM_TEXT
    _refused_or_replaced(done, link)


@pytest.mark.slow
@pytest.mark.physics
@pytest.mark.parametrize(("job", "name"), JOB_FOLDER_CASES)
def test_a_link_at_a_job_output_folder_is_never_followed(
    first_jobs: dict[str, Path], tmp_path: Path, job: str, name: str
) -> None:
    out, elsewhere = _planted_folder(first_jobs[job], tmp_path, name)
    done = _job_again(job, out)
    assert list(elsewhere.iterdir()) == []
    _refused_or_replaced(done, out / name, written=False)


@pytest.mark.slow
def test_a_link_at_an_exported_barn_scenario_is_never_followed(tmp_path: Path) -> None:
    args = [*JOBS["barn"], "--export", str(tmp_path / "X"), "--out", str(tmp_path / "B")]
    assert iapf(args).returncode == 0
    exported = sorted((tmp_path / "X").glob("*.yaml"))
    assert exported
    victim = tmp_path / "victim.txt"
    victim.write_text(VICTIM_TEXT, encoding="utf-8")
    exported[0].unlink()
    exported[0].symlink_to(victim)
    done = iapf(args)
    assert victim.read_text(encoding="utf-8") == VICTIM_TEXT
    _refused_or_replaced(done, exported[0])
