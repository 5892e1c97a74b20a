"""TChecker on the product export of a plan (`mitlkit plan SCENARIO --to tchecker`'s product.tck).

    python3 benchmarks/bench_product.py [SCENARIO ...] [--timeout S]

For each scenario (default: examples/tiny.toml): plans it, exports the product network
(`mitlkit.synthesis.export.product_network`), and runs the header's Büchi check under a CPU limit:
edges, file size, verdict, visited states and TChecker's CPU seconds (`>S`: no verdict within the
limit). Also the plan's certificate's check (`certificate.tck`). Needs the TChecker binaries
(`$MITLKIT_TCHECKER_BIN` or `../shared/bin`); run from the repository root.
"""
from __future__ import annotations

import argparse
import os
import platform
import sys
from pathlib import Path

from mitlkit.exporters import export_text
from mitlkit.exporters import export_certificate
from mitlkit.scenario import load_scenario
from mitlkit.synthesis.export import plan_certificate, product_network
from mitlkit.synthesis.planner import plan

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_tchecker import run_check, tchecker_bin  # noqa: E402 - the same runner as the formula benchmark


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenarios", nargs="*", default=["examples/tiny.toml"])
    ap.add_argument("--timeout", type=float, default=120.0, help="CPU seconds per TChecker check")
    args = ap.parse_args(argv)
    binary = tchecker_bin()
    if binary is None:
        print("TChecker not found")
        return 2
    print(f"{platform.machine()}, {os.cpu_count()} cores, load average {os.getloadavg()[0]:.2f} at start")
    print(f"{'scenario':<22} {'export':<12} {'edges':>7} {'kB':>7} {'verdict':>7} {'states':>9} {'cpu s':>7}")
    for path in args.scenarios:
        p = plan(load_scenario(path))
        if not p.found:
            print(f"{path:<22} no plan")
            continue
        for kind, text in (("product", export_text(product_network(p), "tchecker")),
                           ("certificate", export_certificate(plan_certificate(p), "tchecker"))):
            verdict, cpu, states = run_check(binary, text, args.timeout, 4.0)
            edges = sum(line.startswith("edge:") for line in text.splitlines())
            print(f"{Path(path).stem:<22} {kind:<12} {edges:>7} {len(text) // 1000:>7} {verdict:>7} {states:>9} "
                  f"{cpu:>7.2f}", flush=True)
    print(f"load average {os.getloadavg()[0]:.2f} at the end")
    return 0


if __name__ == "__main__":
    sys.exit(main())
