"""The command line stays light (issue 15.10): `parse`, `compile` and `check` on a formula import
neither numpy, scipy, networkx nor matplotlib, and a command builds only its own parser. Checked in
a fresh interpreter, by the modules loaded, not by timing (timings are in benchmarks/bench_cli.py)."""
from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

from tests.support.paths import ROOT

HEAVY = ("numpy", "scipy", "networkx", "matplotlib")

PROBE = """
import json, sys
from mitlkit.cli import main
code = main(sys.argv[1:])
print(json.dumps({"code": code, "modules": sorted(m for m in sys.modules if m.startswith(("mitlkit", *HEAVY)))}))
"""


def loaded(*argv: str) -> dict:
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    done = subprocess.run([sys.executable, "-c", f"HEAVY = {HEAVY!r}" + PROBE, *argv], cwd=ROOT, env=env,
                          capture_output=True, text=True, timeout=120)
    return json.loads(done.stdout.splitlines()[-1])


@pytest.mark.parametrize("argv", [
    ("parse", "G[0,5] (p -> F[1,2] q)"),
    ("compile", "F[0.2,1.0] green"),
    ("compile", "--to", "uppaal", "F[0.2,1.0] green"),
    ("check", "--wts", "examples/wts_example.json", "F[2,5] green"),
    ("eval", "F[2,5] green", "--word", "examples/word_r1.json"),
])
def test_formula_commands_import_no_numerics(argv):
    got = loaded(*argv)
    assert got["code"] in (0, 1)
    assert not [m for m in got["modules"] if m.split(".")[0] in HEAVY], got["modules"]


def test_a_command_imports_only_its_own_command_module():
    got = loaded("parse", "p")
    commands = {m for m in got["modules"] if m.startswith("mitlkit.commands.") and m != "mitlkit.commands.options"}
    assert commands == {"mitlkit.commands.parse"}


def test_the_probe_sees_numpy_where_a_command_needs_it():
    got = loaded("abstract", "examples/tiny.toml", "--steps", "0")
    assert got["code"] == 0 and "numpy" in got["modules"]
