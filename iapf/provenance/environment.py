"""What a manifest records of the machine and the code: versions, commit, source hash.

Nothing here imports the packages it reports on: versions come from
:mod:`importlib.metadata`, the commit from ``git`` (or :data:`GIT_COMMIT_ENV`).
"""

from __future__ import annotations

import contextlib
import hashlib
import importlib.metadata
import os
import platform
import subprocess
from collections.abc import Mapping
from pathlib import Path
from typing import Any, Final

#: Distributions whose versions are recorded (null when not installed).
RECORDED_PACKAGES: Final = (
    "numpy",
    "pybullet",
    "matplotlib",
    "pydantic",
    "pyyaml",
    "dask",
    "distributed",
    "mujoco",
    "scipy",
    "imageio",
    "pillow",
    "jinja2",
    "tqdm",
)
#: Environment variable naming the source commit where there is no checkout (Docker).
GIT_COMMIT_ENV: Final = "IAPF_GIT_COMMIT"
#: Environment variable naming the base image the Docker image was built on (null elsewhere).
BASE_IMAGE_ENV: Final = "IAPF_BASE_IMAGE"
_CHUNK: Final = 1 << 20


def environment() -> dict[str, Any]:
    """Versions, commit and platform of this process, as the manifest records them."""
    from iapf import __version__

    commit, dirty = git_state()
    return {
        "iapf_version": __version__,
        "git_commit": commit,
        "git_dirty": dirty,
        "source_sha256": source_sha256(),
        "python": platform.python_version(),
        "packages": {name: dist_version(name) for name in RECORDED_PACKAGES},
        "base_image": os.environ.get(BASE_IMAGE_ENV, "").strip() or None,
        "platform": {
            "system": platform.system(),
            "release": platform.release(),
            "machine": platform.machine(),
            "platform": platform.platform(),
        },
    }


def plugin_packages(job: Mapping[str, Any]) -> dict[str, str]:
    """The distributions (name: version) of the plug-in planners and plants ``job`` names.

    Built-in names (and iapf's own entry points) contribute nothing; an unknown or
    ambiguous name is left out (the job refused it before running).
    """
    from iapf.sim.registry import OWN_DISTRIBUTION, PLANNERS, PLANTS, RegistryError

    config = job.get("config", {}) if isinstance(job, Mapping) else {}
    found: dict[str, str] = {}
    for registry, keys in ((PLANNERS, ("planner", "planners")), (PLANTS, ("plant", "plants"))):
        for key in keys:
            value = config.get(key, ()) if isinstance(config, Mapping) else ()
            for name in (value,) if isinstance(value, str) else value:
                try:
                    entry = registry.entry(str(name))
                except RegistryError:
                    continue
                dist, _, version = entry.origin.removeprefix("distribution ").rpartition(" ")
                own = dist in ("", OWN_DISTRIBUTION)  # iapf's own plants are no plug-in
                if entry.origin.startswith("distribution ") and not own:
                    found[dist] = version
    return found


def sha256_file(path: Path) -> str:
    """The hex sha256 of a file's bytes."""
    digest = hashlib.sha256()
    with Path(path).open("rb") as fh:
        while chunk := fh.read(_CHUNK):
            digest.update(chunk)
    return digest.hexdigest()


def source_sha256() -> str:
    """The sha256 of the code that runs: the package's files and the robot assets.

    Files are taken in sorted order as ``iapf/<path>`` and ``sim_assets/<path>`` (names
    that do not depend on where the package is installed, so a checkout and an image
    built from it agree), each as its name, a NUL byte, its size and its bytes.
    Caches (``__pycache__``) and the bundled data copy (``iapf/_data``, installed wheels
    only; the scenarios are hashed one by one, the assets here) are left out.
    """
    from iapf.world.assets import sim_assets_dir

    package_dir = Path(__file__).resolve().parents[1]  # the iapf/ folder
    roots = [("iapf", package_dir)]
    with contextlib.suppress(FileNotFoundError):
        roots.append(("sim_assets", sim_assets_dir()))
    digest = hashlib.sha256()
    for label, root in roots:
        for file in sorted(p for p in root.rglob("*") if p.is_file()):
            rel = file.relative_to(root)
            if "__pycache__" in rel.parts or file.suffix == ".pyc":
                continue
            if label == "iapf" and rel.parts[0] == "_data":
                continue
            data = file.read_bytes()
            digest.update(f"{label}/{rel.as_posix()}\0{len(data)}\0".encode())
            digest.update(data)
    return digest.hexdigest()


def git_state() -> tuple[str | None, bool | None]:
    """The source commit and whether the work tree has uncommitted changes.

    From ``git`` when this package's folder is the ``iapf/`` folder of a git work tree;
    else the commit from :data:`GIT_COMMIT_ENV` (dirtiness unknown); else ``(None, None)``.
    Never raises.
    """
    package_dir = Path(__file__).resolve().parents[1]  # the iapf/ folder
    try:
        top = _git(package_dir, "rev-parse", "--show-toplevel")
        if top is not None and Path(top).resolve() / "iapf" == package_dir:
            commit = _git(package_dir, "rev-parse", "HEAD")
            if commit is not None:
                status = _git(package_dir, "status", "--porcelain", "--untracked-files=no")
                return commit, (None if status is None else status != "")
    except OSError:
        pass
    env = os.environ.get(GIT_COMMIT_ENV, "").strip()
    return (env or None), None


def _git(cwd: Path, *args: str) -> str | None:
    try:
        done = subprocess.run(
            ["git", *args],
            cwd=cwd,
            capture_output=True,
            text=True,
            timeout=10,
            check=False,
        )
    except (OSError, subprocess.SubprocessError):
        return None
    return done.stdout.strip() if done.returncode == 0 else None


def dist_version(name: str) -> str | None:
    try:
        return importlib.metadata.version(name)
    except importlib.metadata.PackageNotFoundError:
        return None
