"""House rules of the physics code, checked on the source."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import iapf

PACKAGE = Path(iapf.__file__).parent
PHYSICS = PACKAGE / "physics"
#: Names the plant binds to pybullet functions or to loops over stepSimulation.
BOUND = {"_pose", "_velocity", "_joints", "_contacts", "step", "place"}


def _pybullet_calls(tree: ast.AST) -> list[tuple[int, str, ast.Call]]:
    calls = []
    for node in ast.walk(tree):
        if not isinstance(node, ast.Call):
            continue
        fn = node.func
        if isinstance(fn, ast.Attribute):
            on_module = isinstance(fn.value, ast.Name) and fn.value.id == "p"
            if on_module or fn.attr in BOUND:
                calls.append((node.lineno, fn.attr, node))
        elif isinstance(fn, ast.Name) and fn.id in BOUND:
            calls.append((node.lineno, fn.id, node))
    return calls


def test_every_pybullet_call_names_its_client() -> None:
    missing = []
    for path in sorted(PHYSICS.glob("*.py")):
        for line, name, call in _pybullet_calls(ast.parse(path.read_text(encoding="utf-8"))):
            if name != "connect" and not any(k.arg == "physicsClientId" for k in call.keywords):
                missing.append(f"{path.name}:{line} {name}")
    assert not missing


def test_the_mujoco_plant_loads_without_pybullet() -> None:
    code = (
        "import sys; import iapf.physics_mujoco.plant, iapf.physics_mujoco.throughput; "
        "sys.exit('pybullet' in sys.modules)"
    )
    assert subprocess.run([sys.executable, "-c", code], check=False).returncode == 0
