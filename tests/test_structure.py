"""The package's shape: layer and independence contracts, each of which can fail."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "iapf"
LINT_IMPORTS = Path(sys.executable).with_name("lint-imports")


def _lint_imports(tree: Path) -> subprocess.CompletedProcess[str]:
    """``lint-imports`` with the project's contracts on the package copied under ``tree``."""
    env = {**os.environ, "PYTHONPATH": str(tree)}
    return subprocess.run(
        [str(LINT_IMPORTS), "--config", str(tree / "pyproject.toml"), "--no-cache"],
        cwd=tree,
        env=env,
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )


@pytest.fixture
def package_copy(tmp_path: Path) -> Path:
    """A copy of ``iapf/`` and ``pyproject.toml`` that lint-imports reads instead of the
    installed package (``PYTHONPATH`` puts it first)."""
    shutil.copytree(PACKAGE, tmp_path / "iapf", ignore=shutil.ignore_patterns("__pycache__"))
    shutil.copy(ROOT / "pyproject.toml", tmp_path / "pyproject.toml")
    return tmp_path


def test_the_contracts_hold_on_the_package(package_copy: Path) -> None:
    result = _lint_imports(package_copy)
    assert result.returncode == 0, result.stdout + result.stderr
    assert "0 broken" in result.stdout


@pytest.mark.parametrize(
    ("module", "bad_import", "contract"),
    [
        ("core/params.py", "import iapf.sim.loop", "Layers"),
        ("world/motion.py", "import iapf.cli", "Nothing below the command line imports it"),
        ("sim/metrics.py", "import pybullet", "pybullet is imported only inside"),
        ("physics/frames.py", "import mujoco", "mujoco is imported only inside"),
        ("sim/plant.py", "import iapf.sim.loop", "No import cycles"),
        ("planners/navfn.py", "import iapf.world.robot", "Layers"),
        ("drive/motor.py", "import iapf.physics.frames", "Layers"),
        ("planners/dwa.py", "import iapf.planners.robust", "dwa and the navigation function are"),
        ("planners/robust.py", "import iapf.planners.route.plan", "The planners beyond the paper"),
        ("planners/route/plan.py", "import iapf.planners.route.follow", "Within the route"),
        ("physics/frames.py", "import iapf.physics_mujoco.mjcf", "The Bullet and MuJoCo plants"),
        ("bench/kinematic.py", "import iapf.bench.barn", "The speed measurements"),
        ("drive/motor.py", "import iapf.drive.timing", "Within the drive"),
    ],
)
def test_a_forbidden_import_breaks_its_contract(
    package_copy: Path, module: str, bad_import: str, contract: str
) -> None:
    target = package_copy / "iapf" / module
    target.write_text(target.read_text() + f"\n{bad_import}  # deliberately forbidden\n")
    result = _lint_imports(package_copy)
    assert result.returncode != 0
    broken = result.stdout.split("Broken contracts", 1)[-1]
    assert contract in broken, result.stdout
