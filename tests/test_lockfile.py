"""requirements/lock.txt: every package pinned with sha256 hashes, and consistent with pyproject."""

from __future__ import annotations

import os
import re
import tomllib
from pathlib import Path

import pytest
from packaging.requirements import Requirement
from packaging.utils import canonicalize_name

ROOT = Path(__file__).resolve().parents[1]
LOCK = ROOT / "requirements" / "lock.txt"
BUILD_IN = ROOT / "requirements" / "build.in"
LOCK_SH = ROOT / "requirements" / "lock.sh"
PYPROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))

ENTRY = re.compile(
    r"^(?P<name>[A-Za-z0-9][A-Za-z0-9._-]*)==(?P<version>[A-Za-z0-9.+!_-]+)"
    r"(?P<hashes>(\s+--hash=sha256:[0-9a-f]{64})+)$"
)


def lock_entries() -> dict[str, tuple[str, int]]:
    """Canonical name -> (version, number of hashes), continuation lines joined."""
    logical: list[str] = []
    pending = ""
    for raw in LOCK.read_text(encoding="utf-8").splitlines():
        line = raw.split(" #", 1)[0].strip() if not raw.lstrip().startswith("#") else ""
        if not line:
            continue
        if line.endswith("\\"):
            pending += line[:-1].strip() + " "
            continue
        logical.append(pending + line)
        pending = ""
    assert not pending, "lock file ends inside a continued line"
    entries: dict[str, tuple[str, int]] = {}
    for line in logical:
        match = ENTRY.match(line)
        assert match, f"not a pinned, hashed requirement: {line[:120]}"
        name = canonicalize_name(match["name"])
        assert name not in entries, f"{name} appears twice"
        entries[name] = (match["version"], match["hashes"].count("--hash="))
    return entries


def declared() -> list[Requirement]:
    project = PYPROJECT["project"]
    reqs = [Requirement(r) for r in project["dependencies"]]
    for extra in project.get("optional-dependencies", {}).values():
        reqs += [Requirement(r) for r in extra]
    return reqs


def test_every_line_is_pinned_with_hashes() -> None:
    entries = lock_entries()
    assert len(entries) >= 20
    assert all(n >= 1 for _, n in entries.values())


def test_lock_covers_every_declared_dependency_at_an_allowed_version() -> None:
    entries = lock_entries()
    for req in declared():
        name = canonicalize_name(req.name)
        assert name in entries, f"{req} from pyproject.toml is not in the lock"
        version = entries[name][0]
        assert req.specifier.contains(version, prereleases=True), f"{name}=={version} vs {req}"
        if "distributed" in req.extras:
            assert "distributed" in entries, "dask[distributed] needs distributed locked"


def test_build_backend_is_locked_so_no_build_isolation_works() -> None:
    build_requires = PYPROJECT["build-system"]["requires"]
    listed = [
        ln.strip()
        for ln in BUILD_IN.read_text(encoding="utf-8").splitlines()
        if ln.strip() and not ln.startswith("#")
    ]
    assert set(build_requires) <= set(listed), "requirements/build.in drifted from pyproject"
    # Beyond them, only what hatchling asks for to build an editable install.
    assert {canonicalize_name(Requirement(r).name) for r in set(listed) - set(build_requires)} <= {
        "editables"
    }
    entries = lock_entries()
    for text in listed:
        req = Requirement(text)
        name = canonicalize_name(req.name)
        assert name in entries, f"build requirement {req} is not in the lock"
        assert req.specifier.contains(entries[name][0])


def test_no_index_urls_or_editable_entries() -> None:
    text = LOCK.read_text(encoding="utf-8")
    for flag in ("--index-url", "--extra-index-url", "--find-links", "-e ", "file://", "git+"):
        assert flag not in text, f"{flag} in the lock"


@pytest.mark.skipif(os.name != "posix", reason="shell script")
def test_lock_script_regenerates_for_linux_x86_64_python311() -> None:
    assert os.access(LOCK_SH, os.X_OK), "requirements/lock.sh must be executable"
    script = LOCK_SH.read_text(encoding="utf-8")
    for needed in ("--generate-hashes", "--python-version 3.11", "x86_64", "requirements/build.in"):
        assert needed in script
    assert "requirements/lock.sh" in LOCK.read_text(encoding="utf-8").splitlines()[1]
