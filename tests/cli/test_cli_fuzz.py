"""Hypothesis fuzz of the whole CLI in process (`mitlkit.cli.main`): random formulas with extreme
constants, random WTS and word files, mutated scenarios from examples/, hostile output paths
(`tests/support/cli_fuzz.py`). The property: exit 0, 1 or 2, no traceback, one error line, every
case within a time budget (each command line carries small `--max-states`/`--max-memory`/
`--max-seconds` budgets). Derandomized, a fixed number of examples: the same cases on every run.
`benchmarks/fuzz_cli.py` runs many more."""
from __future__ import annotations

import atexit
import shutil
import tempfile
from pathlib import Path

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from tests.support.cli_fuzz import prepare, random_case, run_case

#: seconds one case may take (the budgets stop explorations well before; the machine may be loaded)
CASE_SECONDS = 30.0
FOLDER = Path(tempfile.mkdtemp(prefix="mitlkit-fuzz-"))  # shared by the examples (hypothesis runs them in one test)
atexit.register(shutil.rmtree, FOLDER, True)
prepare(FOLDER)


@settings(max_examples=150, deadline=None, derandomize=True, database=None,
          suppress_health_check=[HealthCheck.too_slow])
@given(st.randoms(use_true_random=False))
def test_any_command_line_exits_0_1_or_2_with_one_clean_line(rng):
    outcome = run_case(random_case(rng, FOLDER))
    problem = outcome.problem(CASE_SECONDS)
    assert not problem, f"mitlkit {' '.join(map(repr, outcome.argv))}: {problem}"
