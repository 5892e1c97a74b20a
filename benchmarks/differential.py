"""Differential benchmark: `compile_tba(φ).accepts(w) == evaluate(φ, w)` on many seeded random pairs.

    python3 benchmarks/differential.py [--pairs 100000] [--seed 1] [--depths 1,2,3,4] [--words 10]
                                       [--max-temporal 2] [--max-locations 2000]
                                       [--max-configurations 300000] [--jobs 2]

Pairs are split evenly over the depths; each formula
(`random_case(case_seed(seed, depth, n), depth, words, max_temporal=...)`) is compiled once and
checked on `--words` words. Prints a table by formula depth (pairs, disagreements, compile/accept/
semantics time, pairs per second) and, for every disagreement or compiler error, the replay
information. Compilations needing over `--max-locations` product locations are counted as slow and skipped,
pairs whose acceptance check needs more than `--max-configurations` configurations as big (both
listed at the end, neither hides a disagreement: they are simply not decided). Exit status 0 iff there is no disagreement and no error.
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import time
from dataclasses import dataclass, field
from multiprocessing import Pool
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))  # the repository root: mitlkit, tests.support

from mitlkit.automata.acceptance import accepts  # noqa: E402
from mitlkit.errors import CompileBudgetExceeded, SearchBudgetExceeded  # noqa: E402
from mitlkit.logic.semantics import evaluate  # noqa: E402
from tests.support.generate import case_seed, random_case  # noqa: E402


@dataclass
class Tally:
    """What one batch of cases produced, mergeable across worker processes."""

    formulas: int = 0
    pairs: int = 0
    disagreements: int = 0
    errors: int = 0
    slow: int = 0
    big: int = 0
    accepted: int = 0
    locations: int = 0
    compile_s: float = 0.0
    accept_s: float = 0.0
    semantics_s: float = 0.0
    reports: list[str] = field(default_factory=list)

    def merge(self, other: "Tally") -> None:
        for name in ("formulas", "pairs", "disagreements", "errors", "slow", "big", "accepted", "locations"):
            setattr(self, name, getattr(self, name) + getattr(other, name))
        for name in ("compile_s", "accept_s", "semantics_s"):
            setattr(self, name, getattr(self, name) + getattr(other, name))
        self.reports.extend(other.reports)


def run_case(task: tuple[int, int, int, int, int | None, int, int]) -> tuple[int, Tally]:
    """Compile one random formula and compare acceptance with the semantics on its words."""
    from mitlkit.automata.compile import compile_tba

    seed, depth, n_words, index, max_temporal, max_locations, max_configurations = task
    formula, words = random_case(seed, depth, n_words, max_temporal=max_temporal)
    replay = (f"random_case({seed}, {depth}, {n_words}, max_temporal={max_temporal})"
              f"  # case {index} at depth {depth}")
    t = Tally(formulas=1)
    t0 = time.process_time()
    try:
        tba = compile_tba(formula, max_locations=max_locations)
    except CompileBudgetExceeded:
        t.slow += 1
        t.reports.append(f"SLOW (> {max_locations} product locations to compile)\n  formula: {formula}\n  replay: {replay}")
        return depth, t
    except Exception as e:  # a compiler crash is a finding, not the end of the run
        t.errors += 1
        t.reports.append(f"COMPILE ERROR {type(e).__name__}: {e}\n  formula: {formula}\n  replay: {replay}")
        return depth, t
    t1 = time.process_time()
    t.compile_s += t1 - t0
    t.locations += len(tba.locations)
    for k, w in enumerate(words):
        a0 = time.process_time()
        try:
            got = accepts(tba, w, max_configurations=max_configurations)
        except SearchBudgetExceeded:
            t.big += 1
            t.accept_s += time.process_time() - a0
            t.reports.append(f"BIG (> {max_configurations} configurations to decide acceptance)\n"
                             f"  formula: {formula}\n  word: {json.dumps(w.to_json())}\n  replay: {replay} word {k}")
            continue
        a1 = time.process_time()
        expected = evaluate(formula, w)
        a2 = time.process_time()
        t.accept_s += a1 - a0
        t.semantics_s += a2 - a1
        t.pairs += 1
        t.accepted += expected
        if got != expected:
            t.disagreements += 1
            t.reports.append(f"DISAGREEMENT semantics={expected} automaton={got}\n  formula: {formula}\n"
                             f"  word: {json.dumps(w.to_json())}\n  replay: {replay} word {k}")
    return depth, t


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--pairs", type=int, default=100_000, help="formula×word pairs in total (default 100000)")
    ap.add_argument("--seed", type=int, default=1, help="master seed (default 1)")
    ap.add_argument("--depths", default="1,2,3,4", help="comma-separated formula depths (default 1,2,3,4)")
    ap.add_argument("--words", type=int, default=10, help="words per formula (default 10)")
    ap.add_argument("--max-temporal", type=int, default=2,
                    help="bound on temporal nesting, -1 for none (default 2)")
    ap.add_argument("--max-locations", type=int, default=2000,
                    help="product locations a compilation may explore before the case is skipped as slow (default 2000)")
    ap.add_argument("--max-configurations", type=int, default=300_000,
                    help="configurations an acceptance check may explore before the pair is set aside "
                         "(bounds memory; default 300000)")
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1, help="worker processes (default: all cores)")
    args = ap.parse_args(argv)
    depths = [int(d) for d in args.depths.split(",") if d.strip()]
    if args.pairs < 1 or args.words < 1 or not depths or min(depths) < 0 or args.jobs < 1:
        ap.error("--pairs, --words, --jobs must be positive and --depths non-negative")
    per_depth = -(-args.pairs // (len(depths) * args.words))  # formulas per depth, rounded up
    max_temporal = None if args.max_temporal < 0 else args.max_temporal
    tasks = [(case_seed(args.seed, d, n), d, args.words, n, max_temporal, args.max_locations, args.max_configurations)
             for n in range(per_depth) for d in depths]
    tallies = {d: Tally() for d in depths}
    start = time.perf_counter()
    if args.jobs == 1:
        results = map(run_case, tasks)
        for depth, t in results:
            tallies[depth].merge(t)
    else:
        with Pool(args.jobs) as pool:
            for depth, t in pool.imap_unordered(run_case, tasks, chunksize=16):
                tallies[depth].merge(t)
    wall = time.perf_counter() - start

    total = Tally()
    for t in tallies.values():
        total.merge(t)
    print(f"differential benchmark: seed {args.seed}, {total.pairs} pairs, {args.jobs} job(s), "
          f"{os.cpu_count()} core(s), wall {wall:.1f} s")
    head = (f"{'depth':>5} {'formulas':>8} {'pairs':>7} {'sat%':>5} {'disagree':>8} {'errors':>6} {'slow':>4} {'big':>4} "
            f"{'avg locs':>8} {'compile s':>9} {'accept s':>8} {'sem s':>6} {'pairs/s':>8}")
    print(head)
    print("-" * len(head))
    for d in depths + ["all"]:
        t = total if d == "all" else tallies[d]
        cpu = t.compile_s + t.accept_s + t.semantics_s
        rate = t.pairs / cpu if cpu else float("inf")
        sat = 100 * t.accepted / t.pairs if t.pairs else 0.0
        locs = t.locations / max(t.formulas - t.errors - t.slow, 1)
        print(f"{d!s:>5} {t.formulas:>8} {t.pairs:>7} {sat:>5.1f} {t.disagreements:>8} {t.errors:>6} {t.slow:>4} {t.big:>4} "
              f"{locs:>8.1f} {t.compile_s:>9.2f} {t.accept_s:>8.2f} {t.semantics_s:>6.2f} {rate:>8.0f}")
    print(f"pairs/s (wall clock, all jobs): {total.pairs / wall:.0f}; per-depth times and pairs/s are in CPU "
          f"seconds of the workers (compile + accept + semantics)")
    print(f"disagreements: {total.disagreements}, compiler errors: {total.errors}, "
          f"slow compilations skipped: {total.slow}, pairs over the configuration budget: {total.big}")
    total.reports.sort(key=lambda r: r.startswith(("SLOW", "BIG")))  # disagreements and errors first
    for r in total.reports[:50]:
        print(r)
    if len(total.reports) > 50:
        print(f"... and {len(total.reports) - 50} more")
    return 0 if total.disagreements == 0 and total.errors == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
