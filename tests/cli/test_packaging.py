"""The installed package holds every subpackage of the source tree (a wheel missing one imports
fine from the checkout and fails for every user)."""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from tests.support.paths import ROOT

_LIST = """
import json, pkgutil, mitlkit
names = ["mitlkit"] + [m.name for m in pkgutil.walk_packages(mitlkit.__path__, "mitlkit.") if m.ispkg]
print(json.dumps({"file": mitlkit.__file__, "packages": sorted(names)}))
"""


def _source_packages() -> list[str]:
    return sorted(".".join(p.parent.relative_to(ROOT).parts) for p in (ROOT / "mitlkit").rglob("__init__.py"))


def test_installed_package_has_every_subpackage(tmp_path):
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    proc = subprocess.run([sys.executable, "-c", _LIST], capture_output=True, text=True, cwd=tmp_path, env=env,
                          timeout=120)
    if proc.returncode != 0 and "No module named 'mitlkit'" in proc.stderr:
        pytest.skip("mitlkit is not installed in this environment (only the checkout is importable)")
    assert proc.returncode == 0, proc.stderr
    found = json.loads(proc.stdout)
    if Path(found["file"]).resolve().is_relative_to(ROOT / "mitlkit"):  # (a venv inside the checkout is fine)
        pytest.skip("the installed mitlkit is this checkout (editable install)")
    assert found["packages"] == _source_packages()
