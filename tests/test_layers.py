"""The import graph runs one way: scene -> sensors -> robot -> env -> skills -> eval, with the
planner beside the skills. Every import is counted, module-level or inside a function, since a
late import is still a dependency."""

from __future__ import annotations

import ast
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "vilabot_warp"

#: What each subpackage may import from the kit (beyond itself and the leaf modules).
ALLOWED = {
    "scene": {"text"},
    "sensors": {"scene", "text"},
    "robot": {"scene", "sensors", "text"},
    "env": {"scene", "sensors", "robot", "perception", "text"},
    "skills": {"scene", "sensors", "robot", "env", "perception", "text"},
    "planner": {"scene", "text"},
    "perception": {"scene", "sensors", "text"},
    "text": set(),
    "eval": {"scene", "sensors", "robot", "env", "skills", "planner", "perception", "text"},
}
#: Leaf modules anyone may import (they import nothing of the kit's subpackages).
LEAVES = {"conventions", "errors", "runtime", "paths"}


def _imports(path: Path) -> set[str]:
    tree = ast.parse(path.read_text())
    names = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names.add(node.module)
    return {n for n in names if n.startswith("vilabot_warp.")}


def _layer_of(module: str) -> str:
    return module.split(".")[1]


def test_subpackages_import_only_the_layers_below_them():
    wrong = []
    for path in sorted(PACKAGE.rglob("*.py")):
        rel = path.relative_to(PACKAGE)
        if len(rel.parts) < 2:
            continue  # top-level modules: the leaves and the entry points (cli, demo)
        layer = rel.parts[0]
        for module in _imports(path):
            target = _layer_of(module)
            if target == layer or target in LEAVES:
                continue
            if target not in ALLOWED.get(layer, set()):
                wrong.append(f"{rel}: imports {module}")
    assert not wrong, "imports against the layer order:\n" + "\n".join(wrong)


def test_leaf_modules_import_no_subpackage():
    for name in LEAVES:
        path = PACKAGE / f"{name}.py"
        if path.exists():
            assert all(_layer_of(m) in LEAVES for m in _imports(path)), name
