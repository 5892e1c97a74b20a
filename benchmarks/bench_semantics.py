"""The reference semantics before (a forward scan from every position) and after (one sweep per operator).

    python benchmarks/bench_semantics.py [--chain 100000] [--formulas 40] [--positions 300]

Part 1: `F goal` on a chain word of `--chain` positions (goal only at the last one, the loop). The
scan from every position is quadratic, so "before" is timed on chains of 500-2,000 positions
and extrapolated to `--chain` by its n² growth (printed as such); "after" is timed on the chain
itself. Part 2: `--formulas` random formulas (tests/support/generate.py, depth 4) on random words
stretched to `--positions` positions, every truth vector computed both ways and compared.
"Before" is the previous `_until` (copied below), run inside today's `truth_vector`, so the ratio
is that of the two algorithms alone. Run it from the repository root (it adds the root to sys.path).
"""
from __future__ import annotations

import argparse
import os
import platform
import random
import sys
import time
from contextlib import contextmanager
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from mitlkit.logic import semantics  # noqa: E402
from mitlkit.logic.ast import Interval  # noqa: E402
from mitlkit.logic.parser import parse  # noqa: E402
from mitlkit.logic.words import LassoWord  # noqa: E402
from tests.support.generate import random_formula, random_lasso_word  # noqa: E402


def _above(interval: Interval, d) -> bool:
    """Whether `d` lies beyond the interval's upper end (so every larger difference does too)."""
    return interval.hi is not None and (d > interval.hi or (d == interval.hi and not interval.hi_closed))


def scan_until(word: LassoWord, interval: Interval, left, right):
    """The previous `semantics._until`: a forward scan from every canonical position."""
    m, k = len(word.prefix), len(word.loop)
    out = []
    for i in range(m + k):
        ti = word.time(i)
        holds = False
        j = i
        settled_from = None
        while True:
            d = word.time(j) - ti
            if _above(interval, d):
                break
            c = word.canonical(j)
            if interval.contains(d) and right[c]:
                holds = True
                break
            if not left[c]:
                break
            if not interval.bounded and not interval.below(d) and j >= m:
                if settled_from is None:
                    settled_from = j
                elif j - settled_from + 1 >= k:
                    break
            j += 1
        out.append(holds)
    return tuple(out)


@contextmanager
def before():
    """`semantics.truth_vector` with the previous `_until`."""
    sweep = semantics._until
    semantics._until = scan_until
    try:
        yield
    finally:
        semantics._until = sweep


def timed(fn) -> tuple[float, object]:
    t0 = time.process_time()
    value = fn()
    return time.process_time() - t0, value


def chain(n: int) -> LassoWord:
    return LassoWord(tuple((i, frozenset()) for i in range(n - 1)), ((n - 1, frozenset({"goal"})),), 1)


def stretched_word(rng: random.Random, positions: int) -> LassoWord:
    """A random word of at most `positions` positions: a prefix of up to 3/4 of them, then a loop."""
    return random_lasso_word(rng, max_prefix=positions * 3 // 4, max_loop=max(1, positions // 4))


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--chain", type=int, default=100_000)
    ap.add_argument("--formulas", type=int, default=40)
    ap.add_argument("--positions", type=int, default=300)
    args = ap.parse_args()
    cpu = next((line.split(":", 1)[1].strip() for line in open("/proc/cpuinfo") if line.startswith("model name")),
               platform.processor()) if os.path.exists("/proc/cpuinfo") else platform.processor()
    print(f"machine: {platform.machine()} {cpu}, {os.cpu_count()} cores, Python {platform.python_version()}, "
          f"load {os.getloadavg()[0]:.1f}; CPU seconds (time.process_time)")

    f = parse("F goal")
    rows = []
    small = [(n, timed(lambda n=n: semantics.truth_vector(f, chain(n)))) for n in (500, 1000, 2000)]
    with before():
        old = [(n, timed(lambda n=n: semantics.truth_vector(f, chain(n)))) for n, _ in small]
    for (n, (t_new, v_new)), (_, (t_old, v_old)) in zip(small, old):
        assert v_new == v_old == (True,) * n
        rows.append((f"F goal, chain of {n:,}", t_old, t_new, ""))
    n0, (t0, _) = old[-1]
    t_big, v_big = timed(lambda: semantics.truth_vector(f, chain(args.chain)))
    assert v_big == (True,) * args.chain
    rows.append((f"F goal, chain of {args.chain:,}", t0 * (args.chain / n0) ** 2, t_big,
                 f"before: extrapolated from {n0:,} by n^2"))

    rng = random.Random(2026)
    cases = []
    for _ in range(args.formulas):
        cases.append((random_formula(rng, depth=4, p_temporal=0.7), stretched_word(rng, args.positions)))
    t_new, v_new = timed(lambda: [semantics.truth_vector(g, w) for g, w in cases])
    with before():
        t_old, v_old = timed(lambda: [semantics.truth_vector(g, w) for g, w in cases])
    assert v_new == v_old, "the two algorithms disagree"
    sizes = [len(w.prefix) + len(w.loop) for _, w in cases]
    rows.append((f"{args.formulas} random formulas, words of {min(sizes)}-{max(sizes)} positions", t_old, t_new, ""))

    print(f"{'case':<52} {'before s':>12} {'after s':>9} {'ratio':>9}  note")
    for name, t_old, t_new, note in rows:
        print(f"{name:<52} {t_old:>12.3f} {t_new:>9.3f} {t_old / max(t_new, 1e-9):>9.1f}  {note}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
