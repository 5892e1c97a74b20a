"""Fuzz the whole `mitlkit` CLI in process with many more cases than the test suite runs.

    python benchmarks/fuzz_cli.py [--cases N | --seconds S] [--seed K] [--case-seconds T]

Draws hostile command lines from `tests/support/cli_fuzz.py` (random formulas with extreme
constants, random WTS and word files, mutated scenarios from examples/, hostile output paths; each
with small `--max-states`/`--max-memory`/`--max-seconds` budgets), runs each through
`mitlkit.cli.main`, and checks the property of tests/cli/test_cli_fuzz.py: exit 0, 1 or 2, no
traceback, one error line, within `--case-seconds`. Prints the machine and its load, then how many
cases were tried, the outcomes by exit code and by command, the slowest cases, and every failure
(its command line, to replay). Exit code 1 when a case failed.
"""
from __future__ import annotations

import argparse
import collections
import os
import platform
import random
import shutil
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from tests.support.cli_fuzz import prepare, random_case, run_case  # noqa: E402


def machine() -> str:
    load = os.getloadavg() if hasattr(os, "getloadavg") else ("?",) * 3
    return (f"{platform.platform()} | {platform.processor() or platform.machine()} | {os.cpu_count()} CPUs | "
            f"Python {platform.python_version()} | load {' '.join(f'{x:.2f}' for x in load)}")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    what = ap.add_mutually_exclusive_group()
    what.add_argument("--cases", type=int, help="run this many cases (default 1000)")
    what.add_argument("--seconds", type=float, help="run cases for this long instead")
    ap.add_argument("--seed", type=int, default=0, help="seed of the case generator (a seed replays a run)")
    ap.add_argument("--case-seconds", type=float, default=30.0, help="time budget of one case")
    args = ap.parse_args()
    cases = args.cases if args.cases is not None or args.seconds is not None else 1000
    print(f"machine: {machine()}")
    rng = random.Random(args.seed)
    folder = Path(tempfile.mkdtemp(prefix="mitlkit-fuzz-"))
    prepare(folder)
    codes: collections.Counter = collections.Counter()
    by_command: dict[str, collections.Counter] = collections.defaultdict(collections.Counter)
    failures, slowest = [], []
    start = time.monotonic()
    tried = 0
    try:
        while (tried < cases) if cases is not None else (time.monotonic() - start < args.seconds):
            outcome = run_case(random_case(rng, folder))
            tried += 1
            codes[outcome.code] += 1
            by_command[outcome.argv[0]][outcome.code] += 1
            slowest = sorted(slowest + [(outcome.seconds, outcome.argv)], reverse=True)[:5]
            problem = outcome.problem(args.case_seconds)
            if problem:
                failures.append((outcome.argv, problem))
    finally:
        shutil.rmtree(folder, ignore_errors=True)
    took = time.monotonic() - start
    print(f"tried {tried} cases in {took:.0f} s (seed {args.seed}, {tried / took:.1f} cases/s)")
    print("exit code | cases")
    for code, n in sorted(codes.items(), key=lambda kv: str(kv[0])):
        print(f"{'escaped' if code is None else code:>9} | {n}")
    print("command  | " + " | ".join(f"exit {c}" for c in (0, 1, 2)))
    for command, counts in sorted(by_command.items()):
        print(f"{command:<8} | " + " | ".join(str(counts[c]) for c in (0, 1, 2)))
    print("slowest: " + "; ".join(f"{s:.1f} s {argv[0]}" for s, argv in slowest))
    print(f"failures: {len(failures)}")
    for argv, problem in failures:
        print(f"- mitlkit {' '.join(map(repr, argv))}\n  {problem}")
    return 1 if failures else 0


if __name__ == "__main__":
    raise SystemExit(main())
