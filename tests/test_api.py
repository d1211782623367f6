"""``iapf.api`` is the surface a plug-in or a script imports, and it is enough for one."""

from __future__ import annotations

import ast
import inspect
from pathlib import Path

import iapf.api

ROOT = Path(__file__).resolve().parents[1]


def test_every_public_name_resolves_to_a_documented_object() -> None:
    for name in iapf.api.__all__:
        obj = getattr(iapf.api, name)
        if inspect.isclass(obj) or inspect.isfunction(obj):
            assert obj.__doc__, f"iapf.api.{name} has no documentation"


def _iapf_imports(path: Path) -> set[str]:
    found = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("iapf"):
            found.add(node.module)
        elif isinstance(node, ast.Import):
            found |= {a.name for a in node.names if a.name.startswith("iapf")}
    return found


def test_the_example_plug_in_needs_only_the_api() -> None:
    plugin = ROOT / "examples" / "plugin_planner" / "src"
    modules = set().union(*(_iapf_imports(p) for p in plugin.rglob("*.py")))
    assert modules == {"iapf.api"}
