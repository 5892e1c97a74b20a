"""Wall time of whole `mitlkit` processes (start-up, imports, parser, work, exit): median of 5 runs
after one warm-up run (bytecode cached outside the tree, as an installed package has it).

    python benchmarks/bench_cli.py [--runs 5] [--baseline REV | --no-baseline]

Times `parse`, `compile` and `check` on paper formulas from this checkout and, for the before/after
ratio, from the tree of git revision REV (default: the tree before the lazy CLI of issue 15.10),
unpacked with `git archive` into a temporary directory. The first row is the interpreter alone
(`python -c pass`), the floor of any command. Prints the machine, then one table. Goal of issue
15.10: `parse`/`compile` on a paper formula in at most 0.15 s.
"""
from __future__ import annotations

import argparse
import os
import platform
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
#: the tree before the lazy CLI (every command module imported numpy at start-up)
DEFAULT_BASELINE = "d1f0973"

CASES = [
    ("python -c pass", ["-c", "pass"]),
    ("parse 'F[0.2,1.0] green'", ["-m", "mitlkit.cli", "parse", "F[0.2,1.0] green"]),
    ("parse --help", ["-m", "mitlkit.cli", "parse", "--help"]),
    ("compile 'F[0.2,1.0] green'", ["-m", "mitlkit.cli", "compile", "F[0.2,1.0] green"]),
    ("compile 'G (p -> F[1,2] q)'", ["-m", "mitlkit.cli", "compile", "G (p -> F[1,2] q)"]),
    ("compile --to uppaal 'F[1,2] p'", ["-m", "mitlkit.cli", "compile", "--to", "uppaal", "F[1,2] p"]),
    ("check --wts wts_example.json 'F[2,5] green'",
     ["-m", "mitlkit.cli", "check", "--wts", "examples/wts_example.json", "F[2,5] green"]),
]


def wall(tree: Path, args: list[str], runs: int, pycache: Path) -> tuple[float, float]:
    """Median wall and CPU (user + system) seconds of `python ARGS` run in `tree` with `tree` first
    on the import path; CPU time is the steadier figure on a loaded machine.

    Bytecode is cached under `pycache` (as an installed package has it; nothing is written into
    the tree) and one warm-up run fills it."""
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    env.update(PYTHONPATH=str(tree), PYTHONPYCACHEPREFIX=str(pycache))
    times, cpu = [], []
    for k in range(runs + 1):
        r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
        t0 = time.perf_counter()
        done = subprocess.run([sys.executable, *args], cwd=tree, env=env, stdout=subprocess.DEVNULL,
                              stderr=subprocess.PIPE, timeout=120)
        r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
        if k:
            times.append(time.perf_counter() - t0)
            cpu.append(r1.ru_utime - r0.ru_utime + r1.ru_stime - r0.ru_stime)
        if done.returncode not in (0, 1):
            raise SystemExit(f"{args} failed in {tree}: {done.stderr.decode()[-500:]}")
    return statistics.median(times), statistics.median(cpu)


def unpack(rev: str, into: Path) -> Path | None:
    """The tree of `rev` unpacked into `into` (None when git or the revision is unavailable)."""
    into.mkdir()
    try:
        archive = subprocess.run(["git", "-C", str(ROOT), "archive", rev], check=True, capture_output=True).stdout
        subprocess.run(["tar", "-x", "-C", str(into)], input=archive, check=True)
    except (OSError, subprocess.CalledProcessError):
        return None
    return into


def machine() -> str:
    load = " ".join(f"{x:.2f}" for x in os.getloadavg()) if hasattr(os, "getloadavg") else "?"
    return (f"{platform.platform()} | {platform.processor() or platform.machine()} | {os.cpu_count()} CPUs | "
            f"Python {platform.python_version()} | load average {load}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=5, help="runs per command (the median is shown)")
    ap.add_argument("--baseline", default=DEFAULT_BASELINE, help="git revision for the 'before' column")
    ap.add_argument("--no-baseline", action="store_true", help="time this checkout only")
    args = ap.parse_args()
    print(f"machine: {machine()}")
    with tempfile.TemporaryDirectory() as tmp:
        base = None if args.no_baseline else unpack(args.baseline, Path(tmp) / "before")
        pycache = Path(tmp) / "pycache"
        if base is None and not args.no_baseline:
            print(f"note: revision {args.baseline} not available; no 'before' column")
        head = f"{'command':<46} {'wall (s)':>9} {'cpu (s)':>8}"
        print(f"\n{head}" + (f" {'before wall':>12} {'before cpu':>11} {'ratio cpu':>10}" if base else ""))
        print("-" * (len(head) + (36 if base else 0)))
        for name, argv in CASES:
            now, now_cpu = wall(ROOT, argv, args.runs, pycache)
            row = f"{name:<46} {now:>9.3f} {now_cpu:>8.3f}"
            if base is not None:
                before, before_cpu = wall(base, argv, args.runs, pycache)
                row += f" {before:>12.3f} {before_cpu:>11.3f} {before_cpu / max(now_cpu, 1e-9):>10.2f}"
            print(row)
    print(f"\nmedian of {args.runs} runs of the whole process (cpu = user + system); ratio = before / now; "
          "goal: parse/compile <= 0.15 s wall")


if __name__ == "__main__":
    main()
