"""Benchmark: exhaustive emptiness search of a grid WTS × the TBA of a nested formula.

    python3 benchmarks/bench_emptiness.py [--n 160] [--bound 12] [--repeat 1] [--compiled]
    python3 benchmarks/bench_emptiness.py --graphs      # SCC implementations of mitlkit.graphs
    python3 benchmarks/bench_emptiness.py --chain 100000 [--baseline OLD_CHECKOUT]
    python3 benchmarks/bench_emptiness.py --networks [--n 30] [--baseline OLD_CHECKOUT] [--timeout 60]

The WTS is an n×n grid (moves to the 4 neighbours and staying, weight 1); cells on every 7th
diagonal are labelled `p` (a request), cells in every 6th column `q` (service). The formula is the
response property `G (p -> F[0,b] q)`; by default its automaton is the hand-written one-clock TBA
below (location `wait` with a clock since the oldest open request), with `--compiled` the one of
`mitlkit.compile_tba`. Searches: the batch engine (numpy BFS + scipy SCCs, exhaustive "fewest_steps"), the dfs engine's
exhaustive Couvreur search and its on-the-fly "first", a plain Python breadth-first count, and a
"first" search of an EMPTY product of the same size (the response TBA together with a Büchi
automaton for "infinitely often r", r labelling no cell: generalized Büchi with two automata), by
every engine, which must explore everything to prove emptiness.
`--graphs` times the strongly-connected-component implementations `mitlkit.graphs` chose between
(its iterative Tarjan, networkx, scipy's csgraph including the sparse-matrix construction) on
random successor lists of 100 to 300,000 ids. `--chain N` times `mitlkit check --wts chainN.json
'F goal'` (a chain s0 → … → s(N−1) with `goal` at the end: building, re-checking and printing a
witness of N positions) in a fresh process, and with `--baseline DIR` the same command run from
another checkout (e.g. the main branch before a change), printing the ratio. `--networks` times
`mitlkit check` on a random WTS of n states (default 30) for the depth-4 formula `DEPTH4` and
conjunctions of 6, 8 and 10 responses `G (p_i -> F[0,2] q_i)`: with the formula's network, with
`--flat`, and from the `--baseline` checkout (CPU seconds of the whole process; the verdicts of
network and flat must agree; "budget": the flat compile stopped at its default budget); then `mitlkit plan --mode lasso` of a scenario whose agent a1 must
answer k = 2, 4, 6, 8 request regions `G (p_i -> F[0,0.3] q_i)`, the same three ways.
Reports product states/second (by wall clock and by the process's CPU time, which stays
meaningful when other jobs share the cores), peak traced memory (tracemalloc) and bytes per stored state, plus
the maximum resident set size of the process (resource).
"""
from __future__ import annotations

import argparse
import gc
import os
import resource
import sys
import time
import tracemalloc
from fractions import Fraction

from mitlkit.automata.tba import ClockConstraint as CC, Edge, TimedBuchiAutomaton
from mitlkit.systems.emptiness import reachable_states, search
from mitlkit.systems.product import BuchiWTS


ONE = Fraction(1)  # one shared weight object: the WTS itself should not dominate the profile


class Grid:
    """An implicit n×n grid WTS: states (x, y); never enumerated."""

    def __init__(self, n: int):
        self.n = n
        self.name = f"grid{n}"

    def initial_states(self):
        return [(0, 0)]

    def label(self, s):
        x, y = s
        lab = set()
        if (x + y) % 7 == 3:
            lab.add("p")
        if x % 6 == 5:
            lab.add("q")
        return frozenset(lab)

    def successors(self, s):
        x, y = s
        n = self.n
        out = [("stay", s, ONE)]
        for a, (dx, dy) in (("E", (1, 0)), ("W", (-1, 0)), ("N", (0, 1)), ("S", (0, -1))):
            u, v = x + dx, y + dy
            if 0 <= u < n and 0 <= v < n:
                out.append((a, (u, v), ONE))
        return out


def response_tba(bound: int) -> TimedBuchiAutomaton:
    """G (p -> F[0,b] q): `idle` or `wait` with clock x since the oldest undischarged p."""
    b = Fraction(bound)
    edges = (
        Edge("idle", "idle", negative={"p"}),
        Edge("idle", "idle", positive={"p", "q"}),
        Edge("idle", "wait", positive={"p"}, negative={"q"}, resets={"x"}),
        Edge("wait", "idle", positive={"q"}, constraints=(CC("x", "<=", b),)),
        Edge("wait", "wait", negative={"q"}, constraints=(CC("x", "<=", b),)),
    )
    return TimedBuchiAutomaton(("idle", "wait"), {"idle"}, ("x",), edges, ap={"p", "q"},
                               acceptance=({"idle"},), invariants={"wait": (CC("x", "<=", b),)}, name="resp")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--n", type=int, default=240)
    ap.add_argument("--bound", type=int, default=12)
    ap.add_argument("--compiled", action="store_true", help="use compile_tba('G (p -> F[0,b] q)')")
    ap.add_argument("--no-memory", action="store_true", help="skip the tracemalloc run (it slows Python down)")
    ap.add_argument("--skip-dfs", action="store_true", help="skip the (slower) exhaustive dfs-engine run")
    ap.add_argument("--graphs", action="store_true", help="time the SCC implementations instead")
    ap.add_argument("--chain", type=int, metavar="N", help="time `check` on a chain WTS of N states instead")
    ap.add_argument("--networks", action="store_true",
                    help="time `check` with networks, --flat and (with --baseline) a checkout before on a random WTS")
    ap.add_argument("--baseline", metavar="DIR", help="with --chain / --networks: also time the checkout DIR")
    ap.add_argument("--timeout", type=float, default=60.0, help="with --baseline: seconds per baseline run")
    args = ap.parse_args(argv)
    if args.graphs:
        return bench_graphs()
    if args.chain:
        return bench_chain(args.chain, args.baseline, args.timeout)
    if args.networks:
        bench_networks(args.baseline, args.timeout, args.n if args.n != 240 else 30)
        return bench_plan_networks(args.baseline, args.timeout)
    if args.compiled:
        from mitlkit.automata.compile import compile_tba
        from mitlkit.logic.parser import parse

        tba = compile_tba(parse(f"G (p -> F[0,{args.bound}] q)"))
    else:
        tba = response_tba(args.bound)
    print(f"# grid {args.n}x{args.n}, formula G (p -> F[0,{args.bound}] q), automaton: "
          f"{'compiled' if args.compiled else 'hand-written'} ({len(tba.locations)} locations, {len(tba.clocks)} clocks)")
    print(f"# python {sys.version.split()[0]}")
    rows = []

    def timed(label, fn):
        gc.collect()
        t0, c0 = time.perf_counter(), time.process_time()
        out = fn()
        cpu[label] = time.process_time() - c0
        return out, time.perf_counter() - t0

    cpu: dict[str, float] = {}

    count, dt = timed("bfs", lambda: reachable_states(BuchiWTS(Grid(args.n), tba)))
    rows.append(("dfs engine: reachable (BFS count)", count, dt, cpu["bfs"]))
    run, dt = timed("batch", lambda: search(BuchiWTS(Grid(args.n), tba), strategy="fewest_steps", engine="batch").run)
    st = run.stats if run is not None else None
    rows.append(("batch engine: SCCs + fewest-steps", st.states if st else count, dt, cpu["batch"]))
    if not args.skip_dfs:
        run_d, dt = timed("dfs", lambda: search(BuchiWTS(Grid(args.n), tba), strategy="fewest_steps", engine="dfs").run)
        rows.append(("dfs engine: Couvreur + fewest-steps", run_d.stats.states if run_d else count, dt, cpu["dfs"]))
    run2, dt2 = timed("first", lambda: search(BuchiWTS(Grid(args.n), tba), strategy="first").run)
    rows.append(("dfs engine: first lasso (on the fly)", run2.stats.states if run2 else count, dt2, cpu["first"]))
    # an empty product of the same size: the response TBA and "infinitely often r" (r labels nothing)
    never = TimedBuchiAutomaton(("n", "y"), {"n"}, (), (Edge("n", "n", negative={"r"}), Edge("n", "y", positive={"r"}),
                                                       Edge("y", "y")), ap={"r"}, acceptance=({"y"},), name="GFr")
    for engine in ("batch", "hybrid") + (() if args.skip_dfs else ("dfs",)):
        label = f"empty{engine}"
        res, dt = timed(label, lambda: search(BuchiWTS(Grid(args.n), [tba, never]), strategy="first", engine=engine).run)
        assert res is None
        rows.append((f"empty product, first, {engine} engine", count, dt, cpu[label]))
    print(f"{'search':<40}{'states':>10}{'wall s':>9}{'cpu s':>9}{'states/s wall':>15}{'states/s cpu':>14}")
    for name, n, t, c in rows:
        print(f"{name:<40}{n:>10}{t:>9.2f}{c:>9.2f}{n / t:>15,.0f}{n / max(c, 1e-9):>14,.0f}")
    if st is not None:
        print(f"# transitions: {st.transitions}; BFS depth {len(st.depth_counts) - 1}; "
              f"run: {len(run.prefix)} prefix + {len(run.cycle)} cycle positions")
    t0 = time.perf_counter()
    d = {}
    for i in range(10 ** 6):
        d[(i, i)] = i
    print(f"# machine calibration: 10^6 Python dict inserts in {time.perf_counter() - t0:.2f} s "
          f"(compare runs by it: it grows with the load); load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    del d
    if not args.no_memory:
        gc.collect()
        tracemalloc.start()
        p = BuchiWTS(Grid(args.n), tba)
        r = search(p, strategy="fewest_steps", engine="batch").run
        cur, peak = tracemalloc.get_traced_memory()
        tracemalloc.stop()
        n = r.stats.states if r is not None else count
        print(f"# peak traced memory {peak / 2**20:.1f} MiB = {peak / n:.0f} bytes per stored product state "
              f"(search structures + product tables; {n} states)")
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    print(f"# max resident set size {rss / 1024:.1f} MiB")
    return 0


def bench_graphs() -> int:
    """SCCs of random successor lists: mitlkit.graphs' Tarjan and scipy paths vs networkx."""
    import random

    import networkx as nx

    from mitlkit.graphs import SCIPY_FROM, scipy_components, tarjan_components

    def with_networkx(adj):
        g = nx.DiGraph()
        g.add_nodes_from(range(len(adj)))
        g.add_edges_from((v, t) for v, a in enumerate(adj) for t in a)
        return list(nx.strongly_connected_components(g))

    print(f"# python {sys.version.split()[0]}, {os.cpu_count()} cores, load {os.getloadavg()[0]:.1f}; "
          f"random successor lists, 3 per id (30% random, else the next id); CPU ms per call; "
          f"mitlkit.graphs switches to scipy from {SCIPY_FROM} ids")
    print(f"{'ids':>9}{'tarjan':>10}{'networkx':>10}{'scipy':>10}{'nx/tarjan':>11}{'scipy/tarjan':>14}")
    for n in (100, 300, 1_000, 3_000, 10_000, 300_000):
        rng = random.Random(1)
        adj = [sorted({rng.randrange(n) if rng.random() < 0.3 else min(n - 1, v + 1) for _ in range(3)})
               for v in range(n)]
        reps = max(1, 30_000 // n)
        times, counts = [], []
        for fn in (tarjan_components, with_networkx, scipy_components):
            fn(adj)  # warm-up (imports)
            t0 = time.process_time()
            for _ in range(reps):
                out = fn(adj)
            times.append((time.process_time() - t0) / reps * 1e3)
            counts.append(len(out))
        assert len(set(counts)) == 1, f"the implementations disagree: {counts}"
        t, x, c = times
        print(f"{n:>9}{t:>10.2f}{x:>10.2f}{c:>10.2f}{x / t:>11.1f}{c / t:>14.2f}")
    return 0

def _timed_check(root: str, wts: str, formula: str, timeout: float | None, *extra: str,
                 verdict: bool = False) -> tuple[float, float] | tuple[float, float, bool] | None:
    """(wall s, CPU s) of `mitlkit check --wts WTS FORMULA [EXTRA]` run from checkout `root`, None on
    timeout (in WTS's folder: `python -c` would import a `mitlkit` in the current directory first);
    with `verdict` also whether a run exists (else a "no run" is a failure)."""
    import resource as res
    import subprocess

    code = "import sys; from mitlkit.cli import main; sys.exit(main())"
    env = dict(os.environ, PYTHONPATH=root)
    before = res.getrusage(res.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    try:
        proc = subprocess.run([sys.executable, "-c", code, "check", "--wts", wts, formula, *extra], env=env,
                              cwd=os.path.dirname(wts), capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        return None
    wall = time.perf_counter() - t0
    after = res.getrusage(res.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    if verdict and proc.returncode in (0, 1):
        return wall, cpu, proc.returncode == 0
    if verdict and proc.returncode == 2 and "budget" in proc.stderr:  # e.g. the flat compile's default budget
        return wall, cpu, None
    if proc.returncode != 0 or not proc.stdout.startswith("a run satisfies"):
        raise SystemExit(f"check failed from {root}: {proc.stderr.strip() or proc.stdout[:200]}")
    return wall, cpu


def bench_chain(n: int, baseline: str | None, timeout: float) -> int:
    """`check --wts chainN.json 'F goal'`: witness building, re-check and printing, whole process."""
    import json
    import tempfile
    from pathlib import Path

    here = str(Path(__file__).resolve().parent.parent)
    sizes = sorted({min(500, n), min(2000, n), n})
    print(f"# python {sys.version.split()[0]}, {os.cpu_count()} cores, load {os.getloadavg()[0]:.1f}; "
          f"mitlkit check --wts chainN.json 'F goal' (a witness of N+1 positions), whole process")
    if baseline:
        print(f"# baseline: {baseline} (runs over {timeout:.0f} s are stopped)")
    print(f"{'N':>8}{'wall s':>9}{'cpu s':>8}" + (f"{'base wall':>11}{'base cpu':>10}{'wall ratio':>12}{'cpu ratio':>11}" if baseline else ""))
    with tempfile.TemporaryDirectory() as tmp:
        for size in sizes:
            wts = os.path.join(tmp, f"chain{size}.json")
            with open(wts, "w") as f:
                json.dump({"name": f"chain{size}", "states": [f"s{i}" for i in range(size)], "initial": ["s0"],
                           "ap": ["goal"], "labels": {f"s{i}": ["goal"] if i == size - 1 else [] for i in range(size)},
                           "transitions": [{"source": f"s{i}", "target": f"s{min(i + 1, size - 1)}", "weight": 1}
                                           for i in range(size)]}, f)
            wall, cpu = _timed_check(here, wts, "F goal", None)
            line = f"{size:>8}{wall:>9.2f}{cpu:>8.2f}"
            if baseline:
                got = _timed_check(baseline, wts, "F goal", timeout)
                if got is None:
                    line += f"{'>' + format(timeout, '.0f'):>11}{'':>10}{'>' + format(timeout / wall, '.0f') + 'x':>12}"
                else:
                    line += f"{got[0]:>11.2f}{got[1]:>10.2f}{got[0] / wall:>11.1f}x{got[1] / cpu:>10.1f}x"
            print(line)
    return 0


DEPTH4 = "((((F[2,inf) q) U[8,inf) (F[3,6] q))) U[0,7] (G(6,8] (G(5,7) p)))"


def _random_wts(n: int, ap: list[str], seed: int) -> dict:
    """A random WTS of `n` states, 2 to 3 successors each, weights 1 to 3, each proposition in a
    state's label with probability 1/2 (seeded)."""
    import random

    rng = random.Random(seed)
    states = [f"s{i}" for i in range(n)]
    return {"name": f"random{n}", "states": states, "initial": ["s0"], "ap": ap,
            "labels": {s: [p for p in ap if rng.random() < 0.5] for s in states},
            "transitions": [{"source": s, "target": t, "weight": rng.randint(1, 3)}
                            for s in states for t in rng.sample(states, rng.randint(2, 3))]}


def bench_networks(baseline: str | None, timeout: float, n: int) -> int:
    """`check` with the formula's network (bits raised on demand), `--flat`, and from `baseline` (a
    checkout before the change, whose network product guessed every valuation of the bits at every
    position), on a random WTS: the issue's depth-4 formula and conjunctions of k responses."""
    import json
    import tempfile
    from pathlib import Path

    here = str(Path(__file__).resolve().parent.parent)
    cases = [("depth 4", DEPTH4, ["p", "q"], ()), ("depth 4 (all)", DEPTH4, ["p", "q"], ("--fewest-steps",))]
    for k in (6, 8, 10):
        cases.append((f"k={k} responses", " && ".join(f"G (p{i} -> F[0,2] q{i})" for i in range(k)),
                      [f"p{i}" for i in range(k)] + [f"q{i}" for i in range(k)], ()))
    print(f"# python {sys.version.split()[0]}, {os.cpu_count()} cores, load {os.getloadavg()[0]:.1f}; "
          f"mitlkit check --wts random{n}.json FORMULA (whole process, CPU seconds; runs over {timeout:.0f} s stopped)")
    if baseline:
        print(f"# before: {baseline}")
    head = f"{'formula':<16}{'run':>5}{'network':>9}{'--flat':>9}"
    print(head + (f"{'before':>9}{'before/network':>16}" if baseline else ""))
    with tempfile.TemporaryDirectory() as tmp:
        for name, formula, ap, extra in cases:
            wts = os.path.join(tmp, f"random{n}.json")
            with open(wts, "w") as f:
                json.dump(_random_wts(n, ap, 1), f)
            wall, cpu, found = _timed_check(here, wts, formula, None, *extra, verdict=True)
            flat = _timed_check(here, wts, formula, timeout, "--flat", *extra, verdict=True)
            cell = lambda got: (f"{'>' + format(timeout, '.0f'):>9}" if got is None else  # noqa: E731
                                f"{'budget':>9}" if got[2] is None else f"{got[1]:>9.2f}")
            if flat is not None and flat[2] is not None and flat[2] != found:
                raise SystemExit(f"{name}: the network and --flat disagree")
            line = f"{name:<16}{'yes' if found else 'no':>5}{cpu:>9.2f}{cell(flat)}"
            if baseline:
                got = _timed_check(baseline, wts, formula, timeout, *extra, verdict=True)
                line += cell(got) + (f"{'>' + format(timeout / cpu, '.0f') + 'x':>16}" if got is None else
                                     f"{'-':>16}" if got[2] is None else f"{got[1] / cpu:>15.1f}x")
            print(line)
    return 0


def _response_scenario(k: int) -> dict:
    """Two agents in a 2 x 2 workspace; a1 must answer each request region p_i by reaching q_i
    within 0.3 s (`G (p_i -> F[0,0.3] q_i)`, k conjuncts), a2 stays out of a corner region."""
    services = {}
    for i in range(k):
        x = 0.2 + 1.6 * i / max(k - 1, 1)
        services[f"p{i}"] = {"lower": [x - 0.1, 0.4], "upper": [x + 0.1, 0.6]}
        services[f"q{i}"] = {"lower": [x - 0.15, 0.7], "upper": [x + 0.15, 0.9]}
    services["far"] = {"lower": [1.75, 1.75], "upper": [2.0, 2.0]}
    formula = " && ".join(f"G (p{i} -> F[0,0.3] q{i})" for i in range(k))
    return {"name": f"responses{k}", "dimension": 2, "v_max": 8.0, "lambda": 0.15, "d_max": 0.5, "dt": 0.1,
            "horizon": 3, "well_posedness": "joint", "workspace": {"lower": [0.0, 0.0], "upper": [2.0, 2.0]},
            "agents": [{"name": "a1", "position": [0.6, 0.6], "services": sorted(set(services) - {"far"}),
                        "formula": formula},
                       {"name": "a2", "position": [1.1, 1.3], "services": ["far"], "formula": "G !far"}],
            "services": services, "graph": {"edges": [["a1", "a2"]]}}


def _timed_plan(root: str, scenario: str, timeout: float, *extra: str) -> tuple[float, bool] | None:
    """(CPU s, plan found) of `mitlkit plan SCENARIO --mode lasso [EXTRA]` from checkout `root` in a
    fresh process, None on timeout."""
    import resource as res
    import subprocess

    code = "import sys; from mitlkit.cli import main; sys.exit(main())"
    out = os.path.join(os.path.dirname(scenario), "out")
    before = res.getrusage(res.RUSAGE_CHILDREN)
    try:
        proc = subprocess.run([sys.executable, "-c", code, "plan", scenario, "--mode", "lasso", "--no-progress",
                               "-o", out, *extra], env=dict(os.environ, PYTHONPATH=root),
                              cwd=os.path.dirname(scenario), capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        return None
    after = res.getrusage(res.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    if proc.returncode == 2 and "budget" in proc.stderr:  # e.g. the flat compile's default budget
        return cpu, None
    if proc.returncode not in (0, 1):
        raise SystemExit(f"plan failed from {root}: {proc.stderr.strip()[-300:]}")
    return cpu, proc.returncode == 0


def bench_plan_networks(baseline: str | None, timeout: float) -> int:
    """`plan --mode lasso` of a scenario whose a1 formula is a conjunction of k responses: with
    networks (default), `--flat`, and the `baseline` checkout (which planned with flat TBAs)."""
    import json
    import tempfile
    from pathlib import Path

    here = str(Path(__file__).resolve().parent.parent)
    print(f"# mitlkit plan responsesK.json --mode lasso: a1 answers k requests G (p_i -> F[0,0.3] q_i) "
          f"(whole process, CPU seconds; runs over {timeout:.0f} s stopped)")
    print(f"{'k':>4}{'plan':>6}{'network':>9}{'--flat':>9}" + (f"{'before':>9}{'before/network':>16}" if baseline else ""))
    cell = lambda got: (f"{'>' + format(timeout, '.0f'):>9}" if got is None else  # noqa: E731
                        f"{'budget':>9}" if got[1] is None else f"{got[0]:>9.2f}")
    with tempfile.TemporaryDirectory() as tmp:
        for k in (2, 4, 6, 8):
            path = os.path.join(tmp, f"responses{k}.json")
            with open(path, "w") as f:
                json.dump(_response_scenario(k), f)
            cpu, found = _timed_plan(here, path, None)
            flat = _timed_plan(here, path, timeout, "--flat")
            if flat is not None and flat[1] is not None and flat[1] != found:
                raise SystemExit(f"k={k}: the network and --flat plans disagree")
            line = f"{k:>4}{'yes' if found else 'no':>6}{cpu:>9.2f}{cell(flat)}"
            if baseline:
                got = _timed_plan(baseline, path, timeout)
                line += cell(got) + (f"{'>' + format(timeout / cpu, '.0f') + 'x':>16}" if got is None else
                                     f"{'-':>16}" if got[1] is None else f"{got[0] / cpu:>15.1f}x")
            print(line)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
