"""The package's layout rules that no linter checks: no module reads another module's private names."""
from __future__ import annotations

import ast

from tests.support.paths import ROOT

# namedtuple's API and the module's own names read through `self`/`cls` are not another module's privates
ALLOWED = {"_replace", "_asdict", "_fields", "_make"}


def own_privates(tree: ast.Module) -> set[str]:
    """The private names a module defines: functions, classes, `self._x`/`cls._x`, slots and class variables."""
    names = set()
    for node in ast.walk(tree):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
            names.add(node.name)
        elif isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name) and node.value.id in ("self", "cls"):
            names.add(node.attr)
        elif isinstance(node, ast.Name):
            names.add(node.id)
        elif isinstance(node, ast.Constant) and isinstance(node.value, str):
            names.add(node.value)  # __slots__ entries, setattr names
    return {n for n in names if n.startswith("_")}


def private_uses(path) -> list[str]:
    """`from m import _x`, and `obj._x` for a private `_x` this module does not define, as "line: text"."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    own = own_privates(tree)
    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            out += [f"{node.lineno}: import {a.name}" for a in node.names
                    if a.name.startswith("_") and not a.name.startswith("__")]
        elif isinstance(node, ast.Attribute) and node.attr.startswith("_") and not node.attr.startswith("__") \
                and node.attr not in ALLOWED and node.attr not in own:
            out.append(f"{node.lineno}: .{node.attr}")
    return sorted(out, key=lambda u: int(u.split(":")[0]))


def test_the_check_finds_private_uses(tmp_path):
    src = tmp_path / "m.py"
    src.write_text("from .a import _b, c\nx = ab._dt + self._ok + t._replace(a=1)._asdict()\n"
                   "class A:\n    def f(self, other):\n        return other._ok + other._gone\n")
    assert private_uses(src) == ["1: import _b", "2: ._dt", "5: ._gone"]


def test_no_module_reads_another_modules_private_names():
    found = {str(p.relative_to(ROOT)): u for p in sorted((ROOT / "mitlkit").rglob("*.py")) if (u := private_uses(p))}
    assert not found, found


def test_every_package_docstring_lists_its_modules():
    """Each package's `__init__` docstring names every module and sub-package it holds."""
    import re

    missing = {}
    for init in sorted((ROOT / "mitlkit").rglob("__init__.py")):
        doc = ast.get_docstring(ast.parse(init.read_text(encoding="utf-8"))) or ""
        pkg = init.parent
        names = [p.stem for p in pkg.glob("*.py") if p.stem != "__init__"]
        names += [d.name for d in pkg.iterdir() if (d / "__init__.py").is_file()]
        absent = [n for n in sorted(set(names)) if not re.search(rf"(?<!\w){re.escape(n)}(?!\w)", doc)]
        if absent:
            missing[str(init.relative_to(ROOT))] = absent
    assert not missing, missing
