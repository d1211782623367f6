"""Nothing below the physics packages names them in a string.

The layer contracts (lint-imports) see imports, not a ``"module:attribute"`` string a
registry would import later; this test reads every string literal below
``iapf.physics`` (docstrings aside) for a name of either physics package.
"""

from __future__ import annotations

import ast
import re
from pathlib import Path

from iapf.sim.registry import ALL_PLANTS, PLANTS

PACKAGE = Path(__file__).resolve().parents[1] / "iapf"
BELOW_PHYSICS = ("core", "world", "sim")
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


def test_no_module_below_the_physics_packages_names_them() -> None:
    found = {
        str(path.relative_to(PACKAGE.parent)): hits
        for layer in BELOW_PHYSICS
        for path in sorted((PACKAGE / layer).rglob("*.py"))
        if (hits := physics_strings(path.read_text(encoding="utf-8")))
    }
    assert found == {}


def test_the_physics_plants_are_the_distribution_s_entry_points() -> None:
    assert ALL_PLANTS == ("kinematic", "bullet", "mujoco")
    assert PLANTS.entry("bullet").origin.startswith("distribution iapf ")
    assert PLANTS.entry("mujoco").target == "iapf.physics_mujoco:MujocoPlant"
