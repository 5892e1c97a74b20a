"""Benchmark: abstraction + 10-step product-WTS reachability for the paper's Examples 1-2 at λ = 0.14, 0.21.

Prints, per example, the reachable product-WTS states per step beside the paper's Tables 1-2 and
the seconds taken (the paper's figures are MATLAB on an 8-core 3.6 GHz desktop).

`--wide SCENARIO` instead times the reachability table of a widely branching scenario (default
the 110-cell scenario of the scalability issue), each in a fresh process for its own peak RSS:
before, every joint successor row written out (`method="enumerate"`, stopping at the default
row budget); after, `mitlkit abstract SCENARIO --report` as a user runs it (successor tables,
dense unions). The ratio compares the seconds of the steps both completed. Usage:

    python benchmarks/bench_abstraction.py [--only example2_lambda021] [--steps 10]
    python benchmarks/bench_abstraction.py --wide [benchmarks/scenarios/issue12_110cells.toml]
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import time
from importlib import resources
from pathlib import Path

from mitlkit.abstraction.abstraction import Abstraction
from mitlkit.abstraction.report import PAPER_SECONDS, PAPER_TABLES, paper_key
from mitlkit.scenario import load_scenario

EXAMPLES = ("example1_lambda014", "example1_lambda021", "example2_lambda014", "example2_lambda021")


def run(name: str, steps: int) -> dict:
    with resources.as_file(resources.files("mitlkit.examples").joinpath(f"{name}.toml")) as p:
        sc = load_scenario(p)
    t0 = time.perf_counter()
    ab = Abstraction(sc)
    r = ab.reachable_by_step(steps)
    total = time.perf_counter() - t0
    key = paper_key(ab)
    paper = PAPER_TABLES.get(key, ())
    print(f"\n{name}: N = {sc.N}, λ = {sc.lam}, d_max = {sc.d_max}, v_max = {sc.v_max}, "
          f"{len(ab.cells)} cells, ball radius {max(ab.ball_radii):.4g}")
    print(f"{'step':>4} {'states':>10} {'paper':>10} {'cumulative':>11} {'seconds':>9} {'joint ill-posed':>16}")
    for s in r.steps:
        pp = paper[s.step - 1] if s.step <= len(paper) else ""
        print(f"{s.step:>4} {s.states:>10} {pp:>10} {s.cumulative:>11} {s.seconds:>9.3f} {s.joint_ill_posed:>16}")
    print(f"total {total:.2f} s (abstraction set-up {ab.build_seconds:.3f} s); "
          f"paper: {paper[-1] if paper else '?'} states, {PAPER_SECONDS.get(key, float('nan'))} s in MATLAB")
    return {"name": name, "states": r.steps[-1].states, "seconds": total,
            "paper_states": paper[-1] if paper else None, "paper_seconds": PAPER_SECONDS.get(key)}


WIDE = str(Path(__file__).parent / "scenarios" / "issue12_110cells.toml")

BEFORE = """
import json, sys, time
from mitlkit.abstraction.abstraction import Abstraction
from mitlkit.errors import BudgetExceeded
from mitlkit.scenario import load_scenario
t0 = time.perf_counter()
ab = Abstraction(load_scenario(sys.argv[1]))
try:
    r, stop = ab.reachable_by_step(method="enumerate"), None
except BudgetExceeded as e:
    r, stop = e.stats, str(e).split(" (")[0]
print(json.dumps({"steps": [{"step": s.step, "states": s.states, "seconds": s.seconds} for s in r.steps],
                  "stop": stop, "seconds": time.perf_counter() - t0}))
"""

AFTER = "import sys; from mitlkit.cli import main; raise SystemExit(main(sys.argv[1:]))"


def child(code: str, args: list[str]) -> tuple[dict, float, float, int]:
    """(JSON printed, wall seconds, peak RSS MiB, exit status) of `python -c code args` in a fresh process."""
    t0 = time.perf_counter()
    p = subprocess.Popen([sys.executable, "-c", code, *args], stdout=subprocess.PIPE, stderr=subprocess.DEVNULL,
                         text=True, env=dict(os.environ, PYTHONPATH=str(Path(__file__).parents[1])))
    out = p.stdout.read()
    _, status, usage = os.wait4(p.pid, 0)
    p.returncode = os.waitstatus_to_exitcode(status)
    wall = time.perf_counter() - t0
    rss = usage.ru_maxrss / 1024
    return (json.loads(out) if out.strip().startswith("{") else {}), wall, rss, p.returncode


def wide(path: str) -> None:
    before, b_wall, b_rss, b_code = child(BEFORE, [path])
    after, a_wall, a_rss, a_code = child(AFTER, ["abstract", path, "--report", "--json"])
    a_steps = after.get("reachability", {}).get("steps", [])
    print(f"\n{Path(path).name}: reachability table (--report), each in a fresh process")
    print(f"{'':>8} {'steps':>6} {'states at last':>15} {'wall s':>8} {'peak RSS MB':>12} {'exit':>5}  stop")
    for name, steps, wall, rss, code, stop in (
            ("before", before.get("steps", []), b_wall, b_rss, b_code, before.get("stop") or ""),
            ("after", a_steps, a_wall, a_rss, a_code, "")):
        last = steps[-1]["states"] if steps else "-"
        print(f"{name:>8} {len(steps):>6} {last:>15} {wall:>8.2f} {rss:>12.0f} {code:>5}  {stop}")
    common = min(len(before.get("steps", [])), len(a_steps))
    if common:
        same = all(b["states"] == a["states"] for b, a in zip(before["steps"][:common], a_steps[:common]))
        bs = sum(s["seconds"] for s in before["steps"][:common])
        as_ = sum(s["seconds"] for s in a_steps[:common])
        print(f"steps 1-{common} (both): states {'equal' if same else 'DIFFER'}; {bs:.2f} s before, {as_:.2f} s after, "
              f"ratio {bs / max(as_, 1e-9):.1f}x; after: all {len(a_steps)} steps in {a_wall:.2f} s wall")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--only", choices=EXAMPLES, action="append")
    ap.add_argument("--steps", type=int, default=10)
    ap.add_argument("--wide", nargs="?", const=WIDE, default=None, metavar="SCENARIO",
                    help="time a widely branching scenario's table instead (default: the issue's 110-cell one)")
    args = ap.parse_args()
    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, Python "
          f"{platform.python_version()}")
    if args.wide:
        wide(args.wide)
        return
    rows = [run(n, args.steps) for n in (args.only or EXAMPLES)]
    print(f"\n{'example':<20} {'states@10':>10} {'paper':>10} {'seconds':>9} {'paper s':>9}")
    for r in rows:
        print(f"{r['name']:<20} {r['states']:>10} {r['paper_states'] or '':>10} {r['seconds']:>9.2f} "
              f"{r['paper_seconds'] or '':>9}")


if __name__ == "__main__":
    main()
