"""The image built here: CI's comparison of its results with the host's, the base it records,
the build script's refusals, and (where the image exists) how a run of it is confined."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from iapf.provenance.environment import BASE_IMAGE_ENV, environment
from iapf.provenance.manifest import write_manifest

ROOT = Path(__file__).resolve().parents[1]
COMPARE = ROOT / ".ci" / "compare_results.sh"
BUILD = ROOT / "docker" / "build_local.sh"
IAPF = Path(sys.executable).parent / "iapf"
HEADER = "scenario,planner,reached,d_trav_m,d_min_m,wall_time_s\n"
ROWS = "EN1,iapf,true,10.25,2.5,0.031\nEN2,tapf,false,3.5,1.75,0.052\n"


def host_results(folder: Path) -> Path:
    """A result folder with its manifest, shaped like the main job's."""
    (folder / "figures").mkdir(parents=True)
    (folder / "runs.csv").write_text(HEADER + ROWS, "utf-8")
    (folder / "table2.md").write_text("| env | D_min |\n| EN1 | 2.5 |\n", "utf-8")
    (folder / "figures" / "fig4_en1.png").write_bytes(b"\x89PNG-figure")
    write_manifest(
        folder,
        job={"kind": "evaluate", "config": {}},
        files=["runs.csv", "table2.md", "figures/fig4_en1.png"],
        scenarios={"en1": ROOT / "scenarios" / "en1.yaml"},
        parameters={"planners": ["iapf"]},
        seeds=[],
    )
    return folder


def compare(host: Path, image: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        ["bash", str(COMPARE), str(host), str(image), str(IAPF)],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )


@pytest.fixture
def pair(tmp_path: Path) -> tuple[Path, Path]:
    host = host_results(tmp_path / "host")
    image = tmp_path / "image"
    shutil.copytree(host, image)
    return host, image


def test_ci_comparison_passes_a_faithful_copy(pair: tuple[Path, Path]) -> None:
    host, image = pair
    # The machine's own timing differs, as it does between host and image.
    runs = image / "runs.csv"
    runs.write_text(runs.read_text("utf-8").replace("0.031", "0.9"), "utf-8")
    done = compare(host, image)
    assert done.returncode == 0, done.stdout + done.stderr
    assert "every file" in done.stdout


@pytest.mark.parametrize(
    ("tamper", "named"),
    [
        (lambda d: (d / "runs.csv").write_text(HEADER + ROWS.replace("10.25", "12.5")), "runs.csv"),
        (lambda d: (d / "figures" / "fig4_en1.png").write_bytes(b"\x89PNG-other"), "fig4_en1"),
        (lambda d: (d / "table2.md").unlink(), "table2.md"),
    ],
    ids=["changed-number", "changed-figure", "missing-file"],
)
def test_ci_comparison_fails_on_a_tampered_image_folder(
    pair: tuple[Path, Path], tamper: object, named: str
) -> None:
    host, image = pair
    assert callable(tamper)
    tamper(image)
    done = compare(host, image)
    assert done.returncode == 1, done.stdout + done.stderr
    assert "does not reproduce" in done.stderr
    line = next(ln for ln in done.stdout.splitlines() if named in ln)
    assert "different" in line, done.stdout


def test_ci_comparison_fails_without_the_image_folder(tmp_path: Path) -> None:
    host = host_results(tmp_path / "host")
    done = compare(host, tmp_path / "never-written")
    assert done.returncode == 1
    assert "does not reproduce" in done.stderr


def test_manifest_records_the_base_image(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv(BASE_IMAGE_ENV, "localhost/iapf-base:bookworm-1df51ed1eba5")
    assert environment()["base_image"] == "localhost/iapf-base:bookworm-1df51ed1eba5"
    monkeypatch.delenv(BASE_IMAGE_ENV)
    assert environment()["base_image"] is None


def build_script(*args: str, **env: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        ["bash", str(BUILD), *args],
        capture_output=True,
        text=True,
        timeout=60,
        check=False,
        env={**os.environ, **env},
    )


def test_build_script_refuses_an_unknown_command() -> None:
    done = build_script("deploy", IAPF_ENGINE="true")
    assert done.returncode == 1
    assert "usage:" in done.stderr


def test_build_script_refuses_an_engine_not_on_path() -> None:
    done = build_script("build", IAPF_ENGINE="no-such-engine-here")
    assert done.returncode == 1
    assert "IAPF_ENGINE=no-such-engine-here: not on PATH" in done.stderr


def test_build_script_without_build_needs_the_image(tmp_path: Path) -> None:
    out = tmp_path / "out"
    done = build_script("evaluate", str(out), IAPF_ENGINE="false", IAPF_NO_BUILD="1")
    assert done.returncode == 1
    assert "no image" in done.stderr
    assert not out.exists(), "nothing is written before the image is there"


def test_build_script_cluster_needs_podman(tmp_path: Path) -> None:
    out = tmp_path / "out"
    done = build_script("cluster", str(out), IAPF_ENGINE="true", IAPF_NO_BUILD="1")
    assert done.returncode == 1
    assert "cluster needs podman" in done.stderr
    assert not out.exists()


# ---- a run of the image itself (where podman and the image are there) -------------------------

#: Set (as CI does after building) to make these tests fail, not skip, without the image.
REQUIRE_ENV = "IAPF_REQUIRE_IMAGE"


def podman(*args: str) -> str | None:
    """What ``podman ARGS`` prints with the build script's settings; None when it fails."""
    exe = shutil.which("podman")
    if exe is None:
        return None
    env = {**os.environ, "CONTAINERS_CONF": str(ROOT / "docker" / "containers.conf")}
    done = subprocess.run(
        [exe, *args], capture_output=True, text=True, env=env, timeout=60, check=False
    )
    return done.stdout if done.returncode == 0 else None


def _image_present() -> bool:
    return podman("image", "inspect", "iapf:local") is not None


@pytest.fixture(scope="module")
def image() -> None:
    if not _image_present():
        if os.environ.get(REQUIRE_ENV) == "1":
            pytest.fail("podman or the image iapf:local is missing")
        pytest.skip("podman or the image iapf:local is missing (make image)")


def in_image(*argv: str) -> subprocess.CompletedProcess[str]:
    return build_script("run", *argv, IAPF_ENGINE="podman", IAPF_NO_BUILD="1")


@pytest.mark.slow
def test_image_runs_as_10001_with_no_network_and_a_read_only_root(image: None) -> None:
    script = (
        "import os, pathlib\n"
        "print(os.getuid(), os.getgid())\n"
        "print(sorted(os.listdir('/sys/class/net')))\n"
        "for place in ('/opt/iapf/x', '/x', '/tmp/x', '/results/x'):\n"
        "    try:\n"
        "        pathlib.Path(place).write_text('x')\n"
        "        print(place, 'written')\n"
        "    except OSError:\n"
        "        print(place, 'refused')\n"
        "print(os.environ['IAPF_BASE_IMAGE'])\n"
    )
    volumes_before = podman("volume", "ls", "--quiet")
    done = in_image("python", "-c", script)
    assert done.returncode == 0, done.stdout + done.stderr
    lines = done.stdout.splitlines()
    assert lines[0] == "10001 10001"
    assert lines[1] == "['lo']", "a network interface besides loopback"
    assert lines[2:6] == [
        "/opt/iapf/x refused",
        "/x refused",
        "/tmp/x written",
        "/results/x written",  # with no folder mounted: a volume of the run's own
    ]
    assert lines[6], "the image does not name its base"
    # ... which goes with the run, as the fresh /tmp does.
    assert podman("volume", "ls", "--quiet") == volumes_before
