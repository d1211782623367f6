"""What a user or an attacker hits, through the real command line.

Each test runs ``python -m iapf`` in a fresh process, as a user would, and checks
the exit status and what is printed; each failed before its fix.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from clirun import iapf, one_line, plugin_site

ROOT = Path(__file__).resolve().parents[2]
EN1 = ROOT / "scenarios" / "en1.yaml"

TOY_COMMAND_PLANNER = """
import math

from iapf.api import NoParams, PlannerDeclaration


class Straight:
    name = "straight"
    output = "command"

    def command(self, pose, goal, obstacles):
        heading = math.atan2(goal[1] - pose.y, goal[0] - pose.x)
        error = math.atan2(math.sin(heading - pose.theta), math.cos(heading - pose.theta))
        return (0.5 if abs(error) < 0.5 else 0.0, 2.0 * error)


STRAIGHT = PlannerDeclaration("straight", lambda context: Straight(), NoParams, "command")
"""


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
        tmp_path / "site", "toy-cmd", "toy_cmd", TOY_COMMAND_PLANNER, "straight = toy_cmd:STRAIGHT"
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


# -- item 15: did-you-mean, the subcommand's usage, defaults in --help --------------------


def test_a_mistyped_subcommand_gets_the_closest_name() -> None:
    # 'rn' is one edit from 'run' and two from 'barn': only the closest is offered
    done = iapf(["rn", "EN1"])
    assert done.returncode == 2
    assert "did you mean 'run'?" in done.stderr
    assert "barn" not in done.stderr.split("did you mean", 1)[1]
    # 'banch' is one edit from both 'batch' and 'bench': both, in alphabetical order
    tie = iapf(["banch"])
    assert tie.returncode == 2
    assert "did you mean 'batch' or 'bench'?" in tie.stderr


def test_the_closest_names_do_not_depend_on_the_order_they_are_known_in() -> None:
    from hypothesis import given, settings
    from hypothesis import strategies as st

    from iapf.cli._parser import closest

    names = st.lists(st.text("abcdefr", min_size=1, max_size=8), min_size=1, max_size=8)

    @settings(max_examples=200, deadline=None)
    @given(st.text("abcdefr", min_size=1, max_size=8), names, st.randoms())
    def check(word: str, known: list[str], rng: object) -> None:
        shuffled = list(known)
        rng.shuffle(shuffled)  # type: ignore[attr-defined]
        found = closest(word, known)
        assert found == closest(word, shuffled)
        assert found == sorted(set(found))
        if word in known:  # a known name is its own closest, alone
            assert found == [word]

    check()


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
    study = iapf(["study", "--help"]).stdout
    assert ":mod:" not in study


# -- item 13: every distribution that contributed code is in the manifest -----------------


def test_the_manifest_names_mujoco_and_the_plugin_distribution(tmp_path: Path) -> None:
    site = plugin_site(
        tmp_path / "site", "toy-cmd", "toy_cmd", TOY_COMMAND_PLANNER, "straight = toy_cmd:STRAIGHT"
    )
    out = tmp_path / "r"
    done = iapf(
        ["run", "EN1", "--planner", "straight", "--out", str(out)], env={"PYTHONPATH": str(site)}
    )
    assert done.returncode == 0, done.stderr
    packages = json.loads((out / "manifest.json").read_text(encoding="utf-8"))["packages"]
    assert packages["toy-cmd"] == "1.0"
    assert "mujoco" in packages
    # a run of a built-in planner names no plug-in
    assert iapf(["run", "EN1", "--out", str(tmp_path / "b")]).returncode == 0
    plain = json.loads((tmp_path / "b" / "manifest.json").read_text(encoding="utf-8"))["packages"]
    assert "toy-cmd" not in plain


# -- item 6: names matplotlib would read as mathtext ---------------------------------------

MATHTEXT_NAME = "a $\\\\bad{$ b"


def _short_scene(path: Path, name: str) -> Path:
    path.write_text(
        f"name: {json.dumps(name)}\nstart: {{x: 0.0, y: 0.0, theta: 0.0}}\n"
        "goal: {x: 2.0, y: 0.0}\nobstacles:\n  - {centre: [1.0, 1.0], radius: 0.3}\n"
        "robot: diffbot\n",
        encoding="utf-8",
    )
    return path


def test_a_mathtext_name_draws_in_field_and_evaluate(tmp_path: Path) -> None:
    scene = _short_scene(tmp_path / "dollar.yaml", MATHTEXT_NAME)
    field = iapf(["field", str(scene), "--out", str(tmp_path / "f")])
    assert field.returncode == 0, field.stderr
    evaluate = iapf(
        [
            *("evaluate", "--scenario", str(scene), "--planners", "iapf", "--plants", "kinematic"),
            *("--workers", "0", "--quiet", "--out", str(tmp_path / "e")),
        ]
    )
    assert evaluate.returncode == 0, evaluate.stderr
    assert (tmp_path / "e" / "index.html").is_file()


# -- item 11: figures labelled by the plant that made them --------------------------------


@pytest.mark.slow
@pytest.mark.mujoco
def test_a_mujoco_overlay_and_animation_are_made_and_labelled(tmp_path: Path) -> None:
    pytest.importorskip("mujoco")
    scene = _short_scene(tmp_path / "short.yaml", "short")
    out = tmp_path / "e"
    done = iapf(
        [
            *("evaluate", "--scenario", str(scene), "--planners", "iapf", "--plants"),
            *("kinematic,mujoco", "--workers", "0", "--quiet", "--animate", "--out", str(out)),
        ]
    )
    assert done.returncode == 0, done.stderr
    assert list((out / "figures").glob("overlay_*_mujoco.png"))
    assert list((out / "animations").glob("*.gif"))


def test_overlay_and_animation_legends_name_every_plant(tmp_path: Path) -> None:
    import dataclasses

    from iapf.report.animation import AnimationSettings, _Scene
    from iapf.report.overlay import overlay_figure_obj
    from iapf.sim.loop import simulate
    from iapf.sim.plant import KinematicPlant
    from iapf.world.scenario import load_scenario

    scene = load_scenario(_short_scene(tmp_path / "short.yaml", "short"))
    ideal = simulate(scene, "iapf", KinematicPlant())
    twins = [
        dataclasses.replace(ideal, record=dataclasses.replace(ideal.record, plant=p))
        for p in ("bullet", "mujoco")
    ]
    for twin, label in zip(twins, ("physics (PyBullet)", "physics (MuJoCo)"), strict=True):
        fig = overlay_figure_obj(ideal, twin, scene)
        legends = [ax.get_legend() for ax in fig.axes if ax.get_legend() is not None]
        texts = [t.get_text() for legend in legends for t in legend.get_texts()]
        assert f"{label}: reached" in texts
        assert "ideal (kinematic): reached" in texts
    drawn = _Scene(scene, [ideal, *twins], None, AnimationSettings())
    legend = [t.get_text() for t in drawn.map.get_legend().get_texts()]
    assert any(t.startswith("ideal (kinematic)") for t in legend)
    assert any(t.startswith("physics (PyBullet)") for t in legend)
    assert any(t.startswith("physics (MuJoCo)") for t in legend)


# -- item 4: names that are formulas, table breakers, terminal escapes, bidi overrides -----

EVIL_NAME = '=HYPERLINK(\\"http://x.invalid\\")|b\\e[31mred\\u202Eevil'


def test_a_hostile_name_is_neutralised_in_every_output(tmp_path: Path) -> None:
    scene = tmp_path / "evil.yaml"
    scene.write_text(
        f'name: "{EVIL_NAME}"\nstart: {{x: 0.0, y: 0.0, theta: 0.0}}\ngoal: {{x: 2.0, y: 0.0}}\n'
        "obstacles:\n  - {centre: [1.0, 1.0], radius: 0.3}\nrobot: diffbot\n",
        encoding="utf-8",
    )
    out = tmp_path / "e"
    done = iapf(
        [
            *("evaluate", "--scenario", str(scene), "--planners", "iapf", "--plants", "kinematic"),
            *("--workers", "0", "--quiet", "--out", str(out)),
        ]
    )
    assert done.returncode == 0, done.stderr
    assert "Warning" not in done.stderr  # no glyph of an escape character drawn
    rows = (out / "runs.csv").read_text(encoding="utf-8").splitlines()
    assert rows[1].startswith("\"'=HYPERLINK(")  # text, not a formula
    table = (out / "table2.md").read_text(encoding="utf-8")
    header = next(line for line in table.splitlines() if line.startswith("| criterion"))
    assert ")\\|b" in header  # the name's bar is escaped: one column, not two
    page = (out / "index.html").read_text(encoding="utf-8")
    assert "\u202e" not in page
    assert "\x1b" not in page
    assert "U+202E" in page
    ran = iapf(["run", str(scene), "--out", str(tmp_path / "r")])
    assert ran.returncode == 0, ran.stderr
    assert "\x1b" not in ran.stdout
    assert "\u202e" not in ran.stdout


# -- item 14: PyBullet's banner stays out of the workers' output --------------------------


@pytest.mark.slow
@pytest.mark.physics
def test_bullet_workers_print_no_banner(tmp_path: Path) -> None:
    pytest.importorskip("pybullet")
    args = ["batch", "--random", "2", "--plants", "bullet", "--planners", "iapf"]
    done = iapf([*args, "--workers", "2", "--quiet", "--out", str(tmp_path / "b")])
    assert done.returncode == 0, done.stderr
    # the main process may import PyBullet once, before any bar; no worker prints it
    assert done.stderr.count("pybullet build time") <= 1, done.stderr


# -- item 9: one line and exit 2 where a traceback was -------------------------------------


def test_field_refuses_an_out_that_is_a_file(tmp_path: Path) -> None:
    (tmp_path / "afile").write_text("x", encoding="utf-8")
    done = iapf(["field", "EN1", "--out", str(tmp_path / "afile")])
    assert done.returncode == 2
    assert "exists and is not a folder" in one_line(done)


@pytest.mark.parametrize("tamper", ["huge tolerance", "deep nesting"])
def test_reproduce_refuses_an_unusable_manifest_value_in_one_line(
    tmp_path: Path, tamper: str
) -> None:
    out = tmp_path / "run"
    assert iapf(["run", "EN1", "--out", str(out)]).returncode == 0
    path = out / "manifest.json"
    if tamper == "huge tolerance":
        manifest = json.loads(path.read_text(encoding="utf-8"))
        manifest["tolerance"] = {"columns": {"d_trav_m": {"abs": 10**400}}}
        path.write_text(json.dumps(manifest), encoding="utf-8")
    else:
        text = path.read_text(encoding="utf-8").rstrip().removesuffix("}")
        path.write_text(text + ', "deep": ' + "[" * 200_000 + "]" * 200_000 + "}", "utf-8")
    done = iapf(["reproduce", str(out), "--out", str(tmp_path / "again")])
    assert done.returncode == 2
    assert "manifest.json" in one_line(done)


def _one_stored_batch(out: Path) -> list[str]:
    """Run a one-run batch into ``out``; returns its command line, to run it again."""
    args = ["batch", "--random", "1", "--plants", "kinematic", "--planners", "iapf"]
    args += ["--workers", "0", "--quiet", "--out", str(out)]
    assert iapf(args).returncode == 0
    return args


def test_a_damaged_store_row_is_refused_in_one_line(tmp_path: Path) -> None:
    import sqlite3

    out = tmp_path / "b"
    args = _one_stored_batch(out)
    with sqlite3.connect(out / "runs.sqlite") as db:
        db.execute("UPDATE runs SET extras = '{not json'")
    done = iapf(args)
    assert done.returncode == 2
    assert "runs.sqlite" in one_line(done)


def test_a_file_where_the_trajectories_folder_goes_is_refused(tmp_path: Path) -> None:
    out = tmp_path / "b"
    args = _one_stored_batch(out)
    import shutil

    shutil.rmtree(out / "trajectories")
    (out / "trajectories").write_text("in the way", encoding="utf-8")
    (out / "runs.sqlite").unlink()
    done = iapf(args)
    assert done.returncode == 2
    assert "trajectories: is not a folder" in one_line(done)


def test_a_huge_goal_exponent_is_refused_in_one_line(tmp_path: Path) -> None:
    scene = tmp_path / "n.yaml"
    scene.write_text(
        "name: n\nstart: {x: 0.0, y: 0.0}\ngoal: {x: 2.0, y: 0.0}\nplanners: {iapf: {n: 1.0e6}}\n",
        encoding="utf-8",
    )
    done = iapf(["run", str(scene), "--out", str(tmp_path / "r")])
    assert done.returncode == 2
    assert "planners.iapf.n" in one_line(done)


# -- item 8: a broken or clashing plug-in stops a study before it runs --------------------


@pytest.mark.parametrize(
    ("point", "fragment"),
    [("dwa = no_such_module:make", "claimed 2 times"), ("toy = no_such_module:make", "'toy'")],
)
def test_a_study_with_a_broken_or_clashing_plugin_is_refused(
    tmp_path: Path, point: str, fragment: str
) -> None:
    site = plugin_site(tmp_path / "site", "clash", "unused_module", "", point)
    args = ["study", "--out", str(tmp_path / "s"), "--scenes-per-count", "1"]
    done = iapf(
        [*args, "--max-obstacles", "1", "--plants", "kinematic"], env={"PYTHONPATH": str(site)}
    )
    assert done.returncode == 2
    assert fragment in one_line(done)
    assert not (tmp_path / "s" / "runs.sqlite").exists()  # nothing ran


# -- item 16: the page lists disagreements as a list, the configuration as a table ---------


def test_the_page_shows_the_configuration_as_a_table(tmp_path: Path) -> None:
    out = tmp_path / "e"
    done = iapf(
        [
            *("evaluate", "--scenario", str(EN1), "--planners", "iapf", "--plants", "kinematic"),
            *("--workers", "0", "--quiet", "--no-figures", "--out", str(out)),
        ]
    )
    assert done.returncode == 0, done.stderr
    page = (out / "index.html").read_text(encoding="utf-8")
    assert "<td><code>planners</code></td><td>iapf</td>" in page
    assert '{"animate"' not in page  # no raw JSON of the configuration


def test_the_page_lists_each_disagreement_as_an_item(tmp_path: Path) -> None:
    from iapf.report.html import render_index

    (tmp_path / "ideal_vs_physics.md").write_text(
        "# Ideal vs physics\n\n## Pairs that disagree (2 of 4)\n\n"
        "- EN4 tapf kinematic-bullet: outcomes differ\n- EN5 tapf bullet-mujoco: Fréchet 4 m\n",
        encoding="utf-8",
    )
    page = render_index(tmp_path)
    assert "<li>EN4 tapf kinematic-bullet: outcomes differ</li>" in page
    assert "<li>EN5 tapf bullet-mujoco: Fréchet 4 m</li>" in page


def test_verbose_lists_every_problem_of_a_file(tmp_path: Path) -> None:
    scene = tmp_path / "two.yaml"
    scene.write_text(
        "name: two\nstart: {x: 0.0, y: 0.0}\ngoal: {x: 10.0, why: 5.0}\n", encoding="utf-8"
    )
    quiet = iapf(["run", str(scene), "--out", str(tmp_path / "a")])
    assert quiet.returncode == 2
    assert "(and 1 more problem; iapf -v lists them)" in one_line(quiet)
    loud = iapf(["-v", "run", str(scene), "--out", str(tmp_path / "b")])
    assert loud.returncode == 2
    assert "also goal.y: required field is missing" in loud.stderr


# -- item 9: a disk that fills up mid-batch -----------------------------------------------

#: Runs the batch twice on a small tmpfs of its own (a private mount namespace): first on
#: 200 KiB, which fills after a run or two of the four, then on 20 MiB. Prints each exit
#: status and the store's rows in between; the first run's stderr goes to "$4", outside
#: the full disk, and is printed last.
_FULL_DISK = """
set -u
mount -t tmpfs -o size=200k tmpfs "$1"
cd "$1"
"$2" -m iapf batch --random 4 --plants kinematic --planners iapf --workers 0 --quiet --out b \\
    >/dev/null 2>"$4"
echo "first=$?"
"$2" "$3" b
mount -o remount,size=20m "$1"
"$2" -m iapf batch --random 4 --plants kinematic --planners iapf --workers 0 --quiet --out b \\
    >/dev/null 2>/dev/null
echo "second=$?"
"$2" "$3" b
cat "$4" >&2
"""

#: Prints, for a batch folder, each stored run's status and whether its trajectory file
#: is there and matches the sha256 its row holds.
_STORE_ROWS = """
import hashlib, json, sqlite3, sys
from pathlib import Path
out = Path(sys.argv[1])
query = "SELECT status, trajectory, sha256 FROM runs"
rows = sqlite3.connect(out / "runs.sqlite").execute(query).fetchall()
def whole(rel, digest):
    path = out / rel
    return path.is_file() and hashlib.sha256(path.read_bytes()).hexdigest() == digest
print(json.dumps([[status, whole(rel, digest)] for status, rel, digest in rows]))
"""


def _can_mount_tmpfs(where: Path) -> bool:
    import shutil
    import subprocess

    if shutil.which("unshare") is None:
        return False
    probe = ["unshare", "-rm", "sh", "-c", f"mount -t tmpfs -o size=64k tmpfs {where}"]
    return subprocess.run(probe, capture_output=True, check=False).returncode == 0


def test_a_disk_full_mid_batch_is_one_line_and_the_store_stays_usable(tmp_path: Path) -> None:
    import subprocess
    import sys

    mnt = tmp_path / "mnt"
    mnt.mkdir()
    if not _can_mount_tmpfs(mnt):
        pytest.skip("no private mount namespace here (unshare -rm) to hold a small tmpfs")
    (tmp_path / "full.sh").write_text(_FULL_DISK, encoding="utf-8")
    (tmp_path / "rows.py").write_text(_STORE_ROWS, encoding="utf-8")
    script = [str(tmp_path / n) for n in ("full.sh", "rows.py", "first.err")]
    done = subprocess.run(
        ["unshare", "-rm", "sh", script[0], str(mnt), sys.executable, *script[1:]],
        capture_output=True,
        text=True,
        timeout=600,
        check=False,
        cwd=ROOT,
    )
    lines = done.stdout.splitlines()
    assert lines[0] == "first=2", done.stdout + done.stderr
    assert "Traceback" not in done.stderr
    err = [ln for ln in done.stderr.splitlines() if ln.strip()]
    assert len(err) == 1, done.stderr
    assert "no space left" in err[0]
    kept = json.loads(lines[1])
    assert 0 < len(kept) < 4  # it failed mid-batch, after some runs were stored
    assert all(row == ["done", True] for row in kept)  # each stored run is whole
    assert lines[2] == "second=0", done.stdout
    again = json.loads(lines[3])
    assert len(again) == 4
    assert all(row == ["done", True] for row in again)


@pytest.mark.parametrize("command", [["field", "EN1"], ["run", "EN1"]])
def test_an_out_whose_parent_is_missing_is_refused_and_creates_nothing(
    tmp_path: Path, command: list[str]
) -> None:
    deep = tmp_path / "a" / "new" / "dir"
    done = iapf([*command, "--out", str(deep)])
    assert done.returncode == 2
    line = one_line(done)
    assert str(deep.parent) in line
    assert "does not exist" in line
    assert not (tmp_path / "a").exists()  # no folder made on the way
    # the folder itself is still created when its parent exists
    leaf = iapf([*command, "--out", str(tmp_path / "leaf")])
    assert leaf.returncode == 0, leaf.stderr
    assert (tmp_path / "leaf").is_dir()


# -- item 8: the study counts failed runs per planner --------------------------------------

FACTORY_RAISES = """
from iapf.api import NoParams, PlannerDeclaration


def make(context):
    raise RuntimeError("this factory always breaks")


BREAKS = PlannerDeclaration("breaks", make, NoParams, "command")
"""


def _table_rows(markdown: str) -> dict[str, dict[str, str]]:
    lines = [ln for ln in markdown.splitlines() if ln.startswith("|")]
    header = [c.strip() for c in lines[0].strip("|").split("|")]
    rows = [
        dict(zip(header, (c.strip() for c in ln.strip("|").split("|")), strict=True))
        for ln in lines[2:]
    ]
    return {r["planner"]: r for r in rows}


@pytest.mark.slow
def test_the_study_table_counts_the_failed_runs_of_each_planner(tmp_path: Path) -> None:
    site = plugin_site(
        tmp_path / "site", "toy-raise", "toy_raise", FACTORY_RAISES, "breaks = toy_raise:BREAKS"
    )
    out = tmp_path / "s"
    args = ["study", "--planners", "breaks,iapf", "--plants", "kinematic", "--scenes-per-count"]
    args += ["2", "--max-obstacles", "1", "--workers", "0", "--quiet", "--out", str(out)]
    done = iapf(args, env={"PYTHONPATH": str(site)})
    assert done.returncode == 0, done.stderr
    rows = _table_rows((out / "study.md").read_text(encoding="utf-8"))
    assert rows["breaks"]["runs"] == "2"
    assert rows["breaks"]["failed"] == "2"
    assert rows["iapf"]["failed"] == "0"  # the working planner is not charged with them
    csv_header = (out / "study.csv").read_text(encoding="utf-8").splitlines()[0].split(",")
    assert "failed" in csv_header


# -- item 8: docs/plugins.md says what a broken plug-in does, and it does it ----------------

NOT_CALLABLE = "make = 3\n"
_BATCH_ONE = ["batch", "--random", "1", "--plants", "kinematic", "--workers", "0", "--quiet"]


@pytest.mark.parametrize(
    ("point", "source"),
    [("broken = toy_reg:make", NOT_CALLABLE), ("broken = toy_reg", NOT_CALLABLE)],
    ids=["not callable", "not module:attribute"],
)
@pytest.mark.parametrize("command", ["run", "batch"])
def test_a_registration_problem_is_exit_2_before_any_run(
    tmp_path: Path, point: str, source: str, command: str
) -> None:
    site = plugin_site(tmp_path / "site", "toy-reg", "toy_reg", source, point)
    out = tmp_path / "o"
    args = (
        ["run", "EN1", "--planner", "broken"]
        if command == "run"
        else [*_BATCH_ONE, "--planners", "broken"]
    )
    done = iapf([*args, "--out", str(out)], env={"PYTHONPATH": str(site)})
    assert done.returncode == 2
    assert "'broken'" in one_line(done)
    assert not out.exists()  # nothing ran
    assert "exits with status 2" in (ROOT / "docs" / "plugins.md").read_text(encoding="utf-8")


def test_a_factory_that_raises_is_exit_2_for_run_and_a_failed_run_in_a_batch(
    tmp_path: Path,
) -> None:
    site = plugin_site(
        tmp_path / "site", "toy-raise", "toy_raise", FACTORY_RAISES, "breaks = toy_raise:BREAKS"
    )
    env = {"PYTHONPATH": str(site)}
    run = iapf(["run", "EN1", "--planner", "breaks", "--out", str(tmp_path / "r")], env=env)
    assert run.returncode == 2
    assert "this factory always breaks" in one_line(run)
    out = tmp_path / "b"
    batch = iapf([*_BATCH_ONE, "--planners", "breaks,iapf", "--out", str(out)], env=env)
    assert batch.returncode == 0, batch.stderr
    import csv

    with (out / "runs.csv").open(encoding="utf-8") as fh:
        rows = {r["planner"]: r for r in csv.DictReader(fh)}
    assert rows["breaks"]["status"] == "failed"
    assert "this factory always breaks" in rows["breaks"]["error"]
    assert rows["iapf"]["status"] == "done"


# -- item 11: the camera frame of run --animate shows the robot, the goal and the floor ----


def _strong(image: object, channel: int) -> int:
    import numpy as np

    a = np.asarray(image).astype(int)
    c = a[..., channel]
    others = [a[..., k] for k in range(3) if k != channel]
    return int(np.count_nonzero((c > 100) & (c > others[0] + 50) & (c > others[1] + 50)))


@pytest.mark.slow
@pytest.mark.physics
def test_the_run_animation_camera_shows_robot_goal_and_a_plain_floor(tmp_path: Path) -> None:
    pytest.importorskip("pybullet")
    import numpy as np
    from PIL import Image

    out = tmp_path / "r"
    done = iapf(["run", "EN1", "--plant", "bullet", "--animate", "--out", str(out)])
    assert done.returncode == 0, done.stderr
    gif = Image.open(out / "animation.gif")
    gif.seek(0)
    frame = gif.convert("RGB")
    w, h = frame.size
    camera = frame.crop((int(0.56 * w), int(0.15 * h), int(0.99 * w), int(0.55 * h)))
    assert _strong(camera, 2) > 50  # the robot, blue
    assert _strong(camera, 1) > 10  # the goal post, green, 10 m ahead at the start
    assert _strong(camera, 0) > 50  # the obstacle on the way, red
    binned = (np.asarray(camera) // 16).reshape(-1, 3)
    _, counts = np.unique(binned, axis=0, return_counts=True)
    assert counts.max() / binned.shape[0] > 0.7  # one plain floor, not a checkerboard


def test_barn_export_refuses_a_missing_parent_like_out(tmp_path: Path) -> None:
    data = ROOT / "sim_assets" / "barn"
    deep = tmp_path / "a" / "new" / "dir"
    done = iapf(["barn", str(data), "--worlds", "0", "--export", str(deep)])
    assert done.returncode == 2
    line = one_line(done)
    assert line.startswith("iapf: error: --export ")
    assert "does not exist" in line
    assert not (tmp_path / "a").exists()
    ok = iapf(["barn", str(data), "--worlds", "0", "--export", str(tmp_path / "x")])
    assert ok.returncode == 0, ok.stderr
    assert list((tmp_path / "x").glob("barn_0.yaml"))
