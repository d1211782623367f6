"""Running ``python -m iapf`` as a user would, for the adversarial tests."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path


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
