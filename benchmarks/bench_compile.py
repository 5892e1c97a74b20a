"""Compile-time benchmark of the MITL → TBA compiler: sizes and times on the paper's formulas and scaling families.

    python3 benchmarks/bench_compile.py [--repeat 7] [--k 6] [--check] [--tail N] [--flat-seconds S]

For each formula: locations, edges, clocks, Büchi acceptance sets, and the compile time of
`compile_tba` on the parsed formula (parsing excluded) over `--repeat` runs, each from a cold
compiler (nothing is cached between runs): the best wall-clock time, the median wall-clock time and
the median CPU time of the process. On a shared machine the wall clock includes waiting for a core,
so the load average is printed and goals are judged on the CPU time (which equals the wall-clock time
on an idle machine). Goals (brief, 2-core machine): every paper formula < 10 ms; the 6-conjunct
response < 1 s. `--check` exits 1 when a goal is missed.

The *tail* (`--tail N`, 0 to skip; the goals are stated for N = 1000): N random formulas of depth 3
and N of depth 4 (every operator, fractional bounds, `tests.support.generate.random_formula`,
seeded), each compiled once to a network (`compile_network`) and once flat (`compile_tba` within
`--flat-seconds` and 200,000 locations; a formula past the budget counts as the budget, a lower
bound). It prints p50, p99 and max CPU time of both, the worst formulas, and the response
conjunctions k = 1..20 and the depth-4 formula of the issue as networks. Goals: random depth-4
network p99 ≤ 1 s, response k = 20 network ≤ 0.1 s, the depth-4 formula ≤ 1 s to a network.
Run from the repository root (it imports `tests.support`).
"""
from __future__ import annotations

import argparse
import os
import statistics
import sys
import time

import platform
import random

from mitlkit.automata.compile import compile_tba
from mitlkit.automata.network import compile_network
from mitlkit.errors import CompileBudgetExceeded
from mitlkit.logic.parser import parse

DEPTH4 = "((((F[2,inf) q) U[8,inf) (F[3,6] q))) U[0,7] (G(6,8] (G(5,7) p)))"

PAPER = ["F[1,2] green", "F[0.2,1.0] green", "F[0.1,1.0] orange", "F[0.5,1.5] black", "F[0.3,2.3] gray"]


def responses(k: int, c: str = "2") -> str:
    return " && ".join(f"G (p{i} -> F[0,{c}] q{i})" for i in range(1, k + 1))


def families(k_max: int) -> list[tuple[str, str, float | None]]:
    """(group, formula, goal in seconds or None)."""
    rows: list[tuple[str, str, float | None]] = [("paper", f, 0.010) for f in PAPER]
    rows += [("responses", responses(k), 1.0 if k == 6 else None) for k in range(1, k_max + 1)]
    rows += [("nested", f, None) for f in ["F[1,2] (p U[0,3] q)", "F[0,5] (p U[1,2] q)", "F[1,3] (p U[2,4] q)",
                                           "F[2,4] (p U(1,3] q)"]]
    rows += [("G F", f, None) for f in ["G[0,inf) F[0,1] p", "G[0,inf) F[0,5] p", "G[0,inf) F(0,2] p"]]
    rows += [("dense", f, None) for f in ["G (p -> F[1,2] q)", "G (p -> F[2,3] q)", "G (p -> G[1,2] q)",
                                          "G (p -> F[2,inf) q)", "G (p -> (q U[1,2] r))"]]
    return rows


def measure(text: str, repeat: int) -> tuple[dict, float, float, float]:
    formula = parse(text)
    wall, cpu = [], []
    tba = None
    for _ in range(repeat):
        t0, c0 = time.perf_counter(), time.process_time()
        tba = compile_tba(formula)
        wall.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
    assert tba is not None
    return tba.stats(), min(wall), statistics.median(wall), statistics.median(cpu)


def _cpu(fn, *args, **kw) -> tuple[float, object]:
    c0 = time.process_time()
    out = fn(*args, **kw)
    return time.process_time() - c0, out


def _quantiles(xs: list[float]) -> tuple[float, float, float]:
    xs = sorted(xs)
    p = lambda q: xs[min(len(xs) - 1, int(q * len(xs)))]  # noqa: E731 - nearest rank
    return p(0.5), p(0.99), xs[-1]


def tail(n: int, flat_seconds: float) -> list[str]:
    """The tail table; returns the goals missed."""
    from tests.support.generate import random_formula

    missed = []
    print(f"\ntail: {n} random formulas per depth (seeded), CPU seconds; flat within {flat_seconds:g} s "
          f"(a formula past it counts as {flat_seconds:g} s)")
    print(f"{'depth':>5} {'engine':<8} {'p50':>8} {'p99':>8} {'max':>8} {'over budget':>11}  worst formula")
    for depth in (3, 4):
        rng = random.Random(20261216 + depth)
        formulas = [random_formula(rng, depth=depth) for _ in range(n)]
        rows = {"network": [], "flat": []}
        over = 0
        for f in formulas:
            t, _ = _cpu(compile_network, f)
            rows["network"].append((t, f))
            try:
                t, _ = _cpu(compile_tba, f, max_seconds=flat_seconds)
            except CompileBudgetExceeded:
                t, over = flat_seconds, over + 1
            rows["flat"].append((t, f))
        for engine, xs in rows.items():
            p50, p99, mx = _quantiles([t for t, _ in xs])
            worst = max(xs, key=lambda r: r[0])[1]
            shown = str(worst) if len(str(worst)) <= 60 else str(worst)[:57] + "..."
            print(f"{depth:>5} {engine:<8} {p50:>8.4f} {p99:>8.4f} {mx:>8.3f} "
                  f"{(over if engine == 'flat' else 0):>11}  {shown}")
            if depth == 4 and engine == "network" and p99 > 1.0:
                missed.append(f"depth-4 network p99 {p99:.3f} s > 1 s")
    print(f"\n{'responses k':>11} {'network s':>10} {'components':>10} {'locations':>9}   (flat: 2^k locations)")
    for k in (1, 2, 5, 10, 15, 20):
        f = parse(responses(k))
        best = min(_cpu(compile_network, f)[0] for _ in range(3))
        s = compile_network(f).stats()
        print(f"{k:>11} {best:>10.4f} {s['components']:>10} {s['locations']:>9}")
        if k == 20 and best > 0.1:
            missed.append(f"response k=20 network {best:.3f} s > 0.1 s")
    t, net = _cpu(compile_network, parse(DEPTH4))
    print(f"\nissue's depth-4 formula to a network: {t:.3f} s CPU, {net.stats()}")
    if t > 1.0:
        missed.append("the depth-4 formula's network > 1 s")
    return missed


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=7)
    ap.add_argument("--k", type=int, default=6, help="largest number of conjoined responses")
    ap.add_argument("--check", action="store_true", help="exit 1 if a goal is missed")
    ap.add_argument("--tail", type=int, default=100, help="random formulas per depth for the tail (0: skip)")
    ap.add_argument("--flat-seconds", type=float, default=2.0, help="time budget of one flat compile in the tail")
    args = ap.parse_args(argv)
    header = f"{'group':<10} {'formula':<62} {'locs':>5} {'edges':>6} {'clocks':>6} {'acc':>3} " \
             f"{'best ms':>9} {'median ms':>9} {'cpu ms':>9}  goal (on cpu)"
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}, "
          f"load average {load:.2f} at start\n")
    print(header)
    print("-" * len(header))
    missed = []
    for group, text, goal in families(args.k):
        stats, best, med, cpu = measure(text, args.repeat if text.count("&&") < 4 else max(3, args.repeat // 2))
        ok = "" if goal is None else (f"< {goal * 1000:g} ms " + ("ok" if cpu < goal else "MISSED"))
        if goal is not None and cpu >= goal:
            missed.append(text)
        shown = text if len(text) <= 62 else text[:59] + "..."
        print(f"{group:<10} {shown:<62} {stats['locations']:>5} {stats['edges']:>6} {stats['clocks']:>6} "
              f"{stats['acceptance_sets']:>3} {best * 1000:>9.2f} {med * 1000:>9.2f} {cpu * 1000:>9.2f}  {ok}")
    if args.tail:
        missed += tail(args.tail, args.flat_seconds)
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(f"\nload average {load:.2f} at the end")
    if missed:
        print(f"goals missed: {', '.join(missed)}")
    return 1 if (missed and args.check) else 0


if __name__ == "__main__":
    sys.exit(main())
