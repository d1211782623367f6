"""What a user or an attacker hits, through the real command line (issue 20).

Each test runs ``python -m iapf`` in a fresh process, as a user would, and checks
the exit status and what is printed; each failed before its fix.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
EN1 = ROOT / "scenarios" / "en1.yaml"

TOY_COMMAND_PLANNER = """
import math


class Straight:
    name = "straight"
    output = "command"

    def command(self, pose, goal, obstacles):
        heading = math.atan2(goal[1] - pose.y, goal[0] - pose.x)
        error = math.atan2(math.sin(heading - pose.theta), math.cos(heading - pose.theta))
        return (0.5 if abs(error) < 0.5 else 0.0, 2.0 * error)


def make(scenario):
    return Straight()
"""


def iapf(
    args: list[str], *, cwd: Path | None = None, env: dict[str, str] | None = None
) -> subprocess.CompletedProcess[str]:
    """``python -m iapf ARGS`` in a new interpreter."""
    return subprocess.run(
        [sys.executable, "-m", "iapf", *args],
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
        cwd=cwd,
        env={**os.environ, "MPLBACKEND": "Agg", **(env or {})},
    )


def one_line(done: subprocess.CompletedProcess[str]) -> str:
    """The one line on stderr (PyBullet's banner aside); fails on a traceback."""
    assert "Traceback" not in done.stderr, done.stderr
    lines = [
        ln for ln in done.stderr.splitlines() if ln.strip() and not ln.startswith("pybullet build")
    ]
    assert len(lines) == 1, done.stderr
    return lines[0]


def plugin_site(root: Path, name: str, module: str, source: str, point: str) -> Path:
    """A folder holding an installed distribution with one planner entry point."""
    info = root / f"{name.replace('-', '_')}-1.0.dist-info"
    info.mkdir(parents=True)
    (info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {name}\nVersion: 1.0\n")
    (info / "entry_points.txt").write_text(f"[iapf.planners]\n{point}\n")
    (root / f"{module}.py").write_text(source)
    return root


# -- item 2: reproduce reads only files inside the folder it was given ---------------------


def test_reproduce_refuses_a_manifest_naming_a_foreign_file_without_quoting_it(
    tmp_path: Path,
) -> None:
    out = tmp_path / "run"
    assert iapf(["run", "EN1", "--out", str(out)]).returncode == 0
    foreign = tmp_path / "elsewhere" / "private.yaml"
    foreign.parent.mkdir()
    foreign.write_text("private-token-7f3a: 1\n", encoding="utf-8")
    manifest = json.loads((out / "manifest.json").read_text(encoding="utf-8"))
    manifest["job"]["config"]["scenario"] = str(foreign)
    (out / "manifest.json").write_text(json.dumps(manifest), encoding="utf-8")
    done = iapf(["reproduce", str(out), "--out", str(tmp_path / "again")])
    assert done.returncode == 2
    line = one_line(done)
    assert "job.config.scenario" in line
    assert "outside" in line
    assert "private-token" not in done.stderr + done.stdout
    assert not (tmp_path / "again").exists()


def test_reproduce_still_reruns_a_run_of_a_bundled_scene(tmp_path: Path) -> None:
    # the check refuses foreign files, not every run
    out = tmp_path / "run"
    assert iapf(["run", "EN1", "--out", str(out)]).returncode == 0
    done = iapf(["reproduce", str(out), "--out", str(tmp_path / "again")])
    assert done.returncode == 0, done.stderr


# -- item 5: evaluate with planners that have no field ------------------------------------


@pytest.mark.slow
def test_evaluate_with_command_planners_and_a_plugin_ends_with_a_page(tmp_path: Path) -> None:
    site = plugin_site(
        tmp_path / "site", "toy-cmd", "toy_cmd", TOY_COMMAND_PLANNER, "straight = toy_cmd:make"
    )
    out = tmp_path / "e"
    args = ["evaluate", "--planners", "dwa,iapf-robust,straight", "--plants", "kinematic"]
    args += ["--scenario", str(EN1), "--workers", "0", "--quiet", "--out", str(out)]
    done = iapf(args, env={"PYTHONPATH": str(site)})
    assert done.returncode == 0, done.stderr
    assert (out / "index.html").is_file()
    assert (out / "manifest.json").is_file()
    assert not list((out / "figures").glob("field_*"))  # none of them has a field to map
    assert len((out / "runs.csv").read_text(encoding="utf-8").splitlines()) == 4


# -- item 12: a default --out that does not collide ---------------------------------------


def test_two_runs_of_different_scenes_in_one_folder_both_succeed(tmp_path: Path) -> None:
    first = iapf(["run", "EN1"], cwd=tmp_path)
    second = iapf(["run", "EN2"], cwd=tmp_path)
    assert first.returncode == 0, first.stderr
    assert second.returncode == 0, second.stderr
    folders = sorted(p.name for p in tmp_path.iterdir())
    assert folders == ["run-EN1-iapf-kinematic", "run-EN2-iapf-kinematic"]
    assert "run-SCENARIO-PLANNER-PLANT" in iapf(["run", "--help"]).stdout


# -- item 15: did-you-mean, the subcommand's usage, defaults in --help --------------------


def test_a_mistyped_subcommand_gets_the_closest_name() -> None:
    done = iapf(["rn", "EN1"])
    assert done.returncode == 2
    assert "did you mean 'run'?" in done.stderr


def test_a_mistyped_option_gets_the_closest_option_and_the_subcommand_usage() -> None:
    done = iapf(["run", "EN1", "--planer", "iapf"])
    assert done.returncode == 2
    assert "did you mean '--planner'" in done.stderr
    assert "usage: iapf run" in done.stderr


def test_a_mistyped_choice_gets_the_closest_choice() -> None:
    done = iapf(["run", "EN1", "--planner", "iapff"])
    assert done.returncode == 2
    assert "did you mean 'iapf'" in done.stderr


def test_nothing_close_gets_no_suggestion() -> None:
    done = iapf(["run", "EN1", "--zzzzzz"])
    assert done.returncode == 2
    assert "did you mean" not in done.stderr


def test_help_shows_defaults_and_no_markup() -> None:
    run = iapf(["run", "--help"]).stdout
    assert "(default: kinematic)" in run
    batch = iapf(["batch", "--help"]).stdout
    assert "``" not in batch
