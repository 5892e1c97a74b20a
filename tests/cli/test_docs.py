"""The user documentation runs: every ```python block of README.md and docs/*.md is executed from
the repository root (its `examples/...` paths are relative to it), each block in a fresh namespace,
as pylogics runs the code blocks of its docs. A block that raises fails its test."""
from __future__ import annotations

import re
from pathlib import Path

import pytest
from tests.support.paths import ROOT

DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
_BLOCK = re.compile(r"^```python[ \t]*\n(.*?)^```[ \t]*$", re.MULTILINE | re.DOTALL)


def python_blocks(path: Path) -> list[tuple[int, str]]:
    """(first line number, code) of every ```python block of a Markdown file."""
    text = path.read_text(encoding="utf-8")
    return [(text.count("\n", 0, m.start(1)) + 1, m.group(1)) for m in _BLOCK.finditer(text)]


CASES = [pytest.param(path, line, code, id=f"{path.relative_to(ROOT)}:{line}")
         for path in DOCS for line, code in python_blocks(path)]


def test_the_documentation_has_python_blocks():
    names = {path.name for path, *_ in (c.values for c in CASES)}
    assert {"README.md", "compiler.md", "architecture.md"} <= names


def test_block_extraction_finds_blocks_and_their_lines(tmp_path):
    md = tmp_path / "x.md"
    md.write_text("text\n```python\na = 1\n```\n```sh\nls\n```\n```python\nb = 2\nc = 3\n```\n")
    assert python_blocks(md) == [(3, "a = 1\n"), (9, "b = 2\nc = 3\n")]


@pytest.mark.parametrize("path, line, code", CASES)
def test_python_block_runs_from_the_repository_root(path, line, code, monkeypatch):
    monkeypatch.chdir(ROOT)
    exec(compile(code, f"{path.relative_to(ROOT)}:{line}", "exec"), {"__name__": "__docs__"})
