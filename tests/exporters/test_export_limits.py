"""Clock constants beyond what TChecker and UPPAAL can store are refused; the divergence tick is capped.

TChecker's zones store a bound c as 2c + 1 in 32 bits and reserve 2^30 − 1 for infinity
(`tck-liveness` answers "value out of bounds" at 2^30 − 1, measured), so `CLOCK_CONSTANT_LIMIT` is
2^30 − 2. A formula whose scaled constants exceed it gets a one-line error and exit 2 with
nothing written, for every model-checker format; the network export's tick (period twice the
largest constant, any positive period being exact) is capped at the limit instead of overflowing.
JSON and DOT carry exact rationals and have no such limit.
"""
from __future__ import annotations

import re
import subprocess

import pytest

from mitlkit.cli import main
from mitlkit.exporters.common import CLOCK_CONSTANT_LIMIT

from tests.exporters.test_tchecker import BIN

LIMIT = CLOCK_CONSTANT_LIMIT


@pytest.mark.parametrize("formula", [f"F[0,{LIMIT + 1}] q", f"F[0,1/3] p && F[0,{LIMIT // 3 + 1}] q"])
@pytest.mark.parametrize("how", [["--to", "tchecker"], ["--to", "uppaal"], ["--to", "tchecker", "--flat"]])
def test_a_constant_beyond_the_limit_is_refused_with_nothing_written(tmp_path, capsys, formula, how):
    out = tmp_path / "spec.out"
    assert main(["compile", formula, *how, "-o", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and str(LIMIT) in err and "largest clock constant" in err
    assert not out.exists() and list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("fmt", ["json", "dot"])
def test_exact_formats_keep_large_constants(tmp_path, fmt):
    out = tmp_path / f"spec.{fmt}"
    assert main(["compile", f"F[0,{10 * LIMIT}] q", "--to", fmt, "-o", str(out)]) == 0
    assert str(10 * LIMIT) in out.read_text(encoding="utf-8")


def test_the_progress_checks_add_no_constant(tmp_path):
    """Time divergence needs no constant of its own (the progress labels compare each clock with
    0 and its own largest constant): an export at the limit stays within it."""
    out = tmp_path / "big.tck"
    assert main(["compile", f"G (p -> F[0,{LIMIT}] q) && F (r && G[0,{LIMIT}] !s)", "--to", "tchecker", "-o", str(out)]) == 0
    text = out.read_text(encoding="utf-8")
    assert "progress_" in text
    assert max(int(c) for c in re.findall(r"_c[0-9]*(?:==|>=|<=|<|>)(\d+)", text)) == LIMIT


@pytest.mark.skipif(BIN is None, reason="TChecker not found: set MITLKIT_TCHECKER_BIN or put it in ../shared/bin")
@pytest.mark.parametrize("formula, sat", [(f"F[0,{LIMIT}] p", True), (f"F[0,{LIMIT}] p && G !p", False),
                                          (f"F[0,1/2] p && F[0,{LIMIT // 2}] q", True)])
def test_tchecker_decides_exports_at_the_limit(tmp_path, formula, sat):
    out = tmp_path / "spec.tck"
    assert main(["compile", formula, "--to", "tchecker", "-o", str(out)]) == 0
    command = re.search(r"^# Büchi check: (tck-liveness .*) FILE$", out.read_text(encoding="utf-8"), re.M).group(1)
    tool, *args = command.split()
    run = subprocess.run([str(BIN / tool), *args, str(out)], capture_output=True, text=True, timeout=60)
    assert f"CYCLE {'true' if sat else 'false'}" in run.stdout, run.stdout + run.stderr
