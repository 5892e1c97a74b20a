"""Plan and simulate examples/warehouse.toml (4 robots, shelf, separation, a recurring meeting).

Prints the machine, its load and one table: seconds of the plan (per step) and of the closed-loop
simulation with its team checks, the lasso found and the checks' verdict. The issue's target is a
plan that passes every check within 30 s on 2 cores.

    python benchmarks/bench_warehouse.py
"""
from __future__ import annotations

import os
import platform
import time

import mitlkit


def main() -> None:
    print(f"machine: {platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}, "
          f"load {os.getloadavg()[0]:.1f}")
    sc = mitlkit.load_scenario(os.path.join(os.path.dirname(__file__), "..", "examples", "warehouse.toml"))
    t0, c0 = time.perf_counter(), time.process_time()
    plan = mitlkit.plan(sc)
    t1, c1 = time.perf_counter(), time.process_time()
    report = mitlkit.simulate_plan(sc, plan)
    t2, c2 = time.perf_counter(), time.process_time()
    print("| stage | wall s | cpu s | outcome |")
    print("|---|---:|---:|---|")
    for s in plan.steps:
        print(f"| plan step {s.step} | {s.seconds:.2f} | | {s.states} states, {s.transitions} transitions |")
    lasso = f"prefix {plan.loop.start}, cycle {plan.loop.length}" if plan.found else plan.reason
    print(f"| plan | {t1 - t0:.2f} | {c1 - c0:.2f} | {lasso} |")
    print(f"| simulate | {t2 - t1:.2f} | {c2 - c1:.2f} | {'all checks passed' if report.ok else 'FAILED'}, "
          f"min separation {report.min_separation:.3g}, min obstacle clearance {report.min_obstacle_clearance:.3g} |")
    print(f"| total | {t2 - t0:.2f} | {c2 - c0:.2f} | |")


if __name__ == "__main__":
    main()
