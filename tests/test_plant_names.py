"""Nothing outside the physics packages names them in a string.

The layer contracts (lint-imports) see imports, not a ``"module:attribute"`` string a
registry (or a worker's import of banner-printing libraries) would import later; this
test reads every string literal of the package outside ``iapf.physics`` and
``iapf.physics_mujoco`` (docstrings aside) for a name of either physics package. Their
names live in the distribution's entry points (``pyproject.toml``).
"""

from __future__ import annotations

import ast
import re
import subprocess
import sys
from pathlib import Path

from iapf.sim.registry import ALL_PLANTS, PLANTS

PACKAGE = Path(__file__).resolve().parents[1] / "iapf"
ENGINE_PACKAGES = ("physics", "physics_mujoco")
ENGINE_PACKAGE = re.compile(r"\biapf\.physics(_mujoco)?\b")


def physics_strings(source: str) -> list[str]:
    """String literals of ``source`` (docstrings aside) that name a physics package."""
    tree = ast.parse(source)
    docstrings = {
        id(node.body[0].value)
        for node in ast.walk(tree)
        if isinstance(node, ast.Module | ast.ClassDef | ast.FunctionDef | ast.AsyncFunctionDef)
        and node.body
        and isinstance(node.body[0], ast.Expr)
        and isinstance(node.body[0].value, ast.Constant)
    }
    return [
        node.value
        for node in ast.walk(tree)
        if isinstance(node, ast.Constant)
        and isinstance(node.value, str)
        and id(node) not in docstrings
        and ENGINE_PACKAGE.search(node.value)
    ]


def test_the_check_finds_a_plant_named_in_a_string() -> None:
    table = '"""Plants."""\nPLANTS = {"bullet": "iapf.physics.bullet_plant:BulletPlant"}\n'
    assert physics_strings(table) == ["iapf.physics.bullet_plant:BulletPlant"]
    assert physics_strings('"""The iapf.physics package is above."""\n') == []


def test_no_module_outside_the_physics_packages_names_them() -> None:
    found = {
        str(path.relative_to(PACKAGE.parent)): hits
        for path in sorted(PACKAGE.rglob("*.py"))
        if path.relative_to(PACKAGE).parts[0] not in ENGINE_PACKAGES
        and (hits := physics_strings(path.read_text(encoding="utf-8")))
    }
    assert found == {}


def test_a_worker_s_quiet_imports_are_the_plants_entry_points_read_without_importing() -> None:
    code = (
        "import sys\n"
        "from iapf.batch.quiet import quiet_imports\n"
        "print(','.join(quiet_imports()))\n"
        "print(any(m in sys.modules for m in ('pybullet', 'mujoco', *quiet_imports())))\n"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True
    ).stdout.split()
    targets = {PLANTS.entry(name).target.partition(":")[0] for name in ("bullet", "mujoco")}
    assert set(out[0].split(",")) == targets
    assert out[1] == "False"  # naming them imported none of them


def test_the_physics_plants_are_the_distribution_s_entry_points() -> None:
    assert ALL_PLANTS == ("kinematic", "bullet", "mujoco")
    assert PLANTS.entry("bullet").origin.startswith("distribution iapf ")
    assert PLANTS.entry("mujoco").target == "iapf.physics_mujoco:MujocoPlant"
