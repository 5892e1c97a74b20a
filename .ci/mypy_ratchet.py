"""The mypy ratchet: the count of mypy errors in mitlkit may only go down.

Runs mypy with the configuration of pyproject.toml and compares the count of errors with the one
committed in `.ci/mypy-baseline`: more fails (fix the new errors: the list is printed), fewer
passes and says to lower the baseline (commit the new count so it cannot rise again).
Run from the repository root: `python .ci/mypy_ratchet.py`.
"""
from __future__ import annotations

import re
import sys
from pathlib import Path

from mypy import api

BASELINE = Path(__file__).with_name("mypy-baseline")


def main() -> int:
    out, err, _ = api.run([])
    errors = [line for line in out.splitlines() if re.search(r":\d+: error:", line)]
    allowed = int(BASELINE.read_text(encoding="utf-8").split()[0])
    if err.strip():
        print(err, file=sys.stderr)
        return 2
    if len(errors) > allowed:
        print("\n".join(errors))
        print(f"mypy ratchet: {len(errors)} errors, more than the baseline {allowed} ({BASELINE}): fix the new ones")
        return 1
    note = f"; lower {BASELINE} to {len(errors)}" if len(errors) < allowed else ""
    print(f"mypy ratchet: {len(errors)} errors (baseline {allowed}){note}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
