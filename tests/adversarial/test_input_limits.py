"""Counts and sizes past their limits are refused fast, in one line naming the limit (item 3).

Every case goes through the real command line (forked from one interpreter that has
imported the package, so the time measured is the command's own, not Python's start).
The bound is on the child's CPU time (user + system): on these shared machines the wall
time of the same refusal swings with the other jobs' load (1.4-3.1 s wall, 0.35 s CPU,
measured under a load of 15 for the 1,001-obstacle file, most of it parsing the YAML).
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from iapf.world.caps import CAPS, MAX_OBSTACLES, caps_markdown

HERE = Path(__file__).parent
ROOT = HERE.parents[1]
#: Longest a refusal may take [s].
REFUSED_WITHIN_S = 2.0


def _forked(jobs: list[list[str]]) -> list[dict[str, object]]:
    done = subprocess.run(
        [sys.executable, str(HERE / "forkrun.py"), "60"],
        input=json.dumps(jobs),
        capture_output=True,
        text=True,
        timeout=600,
        check=True,
    )
    return list(json.loads(done.stdout))


def _scene(path: Path, obstacles: int, name: str = "many") -> Path:
    lines = [f"name: {json.dumps(name)}", "start: {x: 0.0, y: 0.0}", "goal: {x: 1.0, y: 0.0}"]
    lines.append("allow_overlap: true")
    lines.append("obstacles:")
    lines += [
        f"  - {{centre: [{5 + k % 100}, {5 + k // 100}], radius: 0.1}}" for k in range(obstacles)
    ]
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path


def _batch(*flags: str, out: Path) -> list[str]:
    common = ["--plants", "kinematic", "--planners", "iapf", "--workers", "0", "--quiet"]
    return ["batch", *flags, *common, "--out", str(out)]


@pytest.fixture(scope="module")
def refusals(tmp_path_factory: pytest.TempPathFactory) -> dict[str, tuple[dict[str, object], str]]:
    """Each over-limit input with the fragment its one line must hold."""
    tmp = tmp_path_factory.mktemp("caps")
    many = _scene(tmp / "many.yaml", MAX_OBSTACLES + 1)
    long_name = _scene(tmp / "long.yaml", 1, name="n" * 200_000)
    cases: dict[str, tuple[list[str], str]] = {
        "random": (_batch("--random", "100000000", out=tmp / "a"), "less than or equal to 100000"),
        "seed negative": (_batch("--random", "1", "--seed", "-1", out=tmp / "b"), "seed"),
        "seed huge": (_batch("--random", "1", "--seed", str(10**30), out=tmp / "c"), "seed"),
        "obstacles flag": (
            _batch("--random", "1", "--obstacles", "100000", out=tmp / "d"),
            "less than or equal to 1000",
        ),
        "obstacles file": (["run", str(many), "--out", str(tmp / "e")], "at most 1000 items"),
        "field obstacles": (["field", str(many), "--out", str(tmp / "f")], "at most 1000 items"),
        "name": (["run", str(long_name), "--out", str(tmp / "g")], "at most 200 characters"),
        "sweep": (
            _batch("--random", "1", "--sweep", "xi=" + ",".join(["1"] * 5000), out=tmp / "h"),
            "at most 1000 are allowed",
        ),
    }
    results = _forked([args for args, _ in cases.values()])
    return {k: (r, cases[k][1]) for k, r in zip(cases, results, strict=True)}


CASES = (
    "random",
    "seed negative",
    "seed huge",
    "obstacles flag",
    "obstacles file",
    "field obstacles",
    "name",
    "sweep",
)


@pytest.mark.parametrize("case", CASES)
def test_past_the_limit_is_refused_in_one_line_within_two_seconds(
    refusals: dict[str, tuple[dict[str, object], str]], case: str
) -> None:
    result, fragment = refusals[case]
    stderr = str(result["stderr"])
    assert result["status"] == 2, stderr
    assert "Traceback" not in stderr
    lines = [ln for ln in stderr.splitlines() if ln.strip()]
    assert len(lines) == 1, stderr
    assert fragment in lines[0]
    assert float(str(result["cpu_seconds"])) < REFUSED_WITHIN_S
    assert float(str(result["seconds"])) < 10 * REFUSED_WITHIN_S  # and not waiting either


def test_at_the_limit_is_accepted(tmp_path: Path) -> None:
    # the limit is a bound, not a refusal of everything: 1,000 obstacles still load
    from iapf.world.scenario import load_scenario

    scene = load_scenario(_scene(tmp_path / "at.yaml", MAX_OBSTACLES))
    assert len(scene.obstacles) == MAX_OBSTACLES


def test_the_documented_table_is_the_table_in_the_code() -> None:
    text = (ROOT / "docs" / "limits.md").read_text(encoding="utf-8")
    inside = text.split("<!-- caps-table -->\n", 1)[1].split("<!-- /caps-table -->", 1)[0]
    assert inside == caps_markdown()
    assert len(CAPS) >= 15
