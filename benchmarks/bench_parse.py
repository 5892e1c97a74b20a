"""Parser start-up and big-formula benchmark: whole processes, then passes over long formulas.

    python benchmarks/bench_parse.py [--runs 9]

Part 1 times whole Python processes (median wall and CPU seconds of `--runs`; CPU is steadier on a
loaded machine): an empty one, the way the parser was
started before (lark's tables analysed from the grammar in every process, a parse tree, then a
transformer pass) and `mitlkit.parse` now (tables from lark's cache, nodes built while reducing),
and prints the ratio. Part 2 times parse / print / NNF / evaluate / hash on the long formulas of
issue 14 in this process. Run it from the repository root (it adds the root to sys.path).
"""
from __future__ import annotations

import argparse
import os
import platform
import resource
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

FORMULA = "F[0.2,1.0] green"

BEFORE = f"""
from lark import Lark, Transformer
from mitlkit.logic.parser import grammar_text
parser = Lark(grammar_text(), parser="lalr", lexer="contextual", maybe_placeholders=False)
Transformer().transform(parser.parse({FORMULA!r}))
"""
AFTER = f"import mitlkit; mitlkit.parse({FORMULA!r})"


def process_time(code: str, runs: int) -> tuple[float, float]:
    """Median wall and CPU (user + system) seconds of a Python process running `code`."""
    env = dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    env.pop("PYTHONDONTWRITEBYTECODE", None)  # time what an installed package does: bytecode is cached
    subprocess.run([sys.executable, "-c", AFTER], check=True, env=env)  # fill lark's and Python's caches
    walls, cpus = [], []
    for _ in range(runs):
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-c", code], check=True, env=env)
        walls.append(time.perf_counter() - t0)
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpus.append(after.ru_utime - before.ru_utime + after.ru_stime - before.ru_stime)
    return statistics.median(walls), statistics.median(cpus)


def timed(fn) -> float:
    t0 = time.perf_counter()
    fn()
    return time.perf_counter() - t0


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=9)
    args = ap.parse_args()
    print(f"machine: {platform.machine()} {platform.processor() or ''}, {os.cpu_count()} cores, "
          f"Python {platform.python_version()}, load {os.getloadavg()[0]:.1f}")
    print("\n| process | median wall s | median CPU s |\n|---|---:|---:|")
    rows = {"python -c pass": process_time("pass", args.runs),
            "before: analyse grammar + tree + transform": process_time(BEFORE, args.runs),
            "after: mitlkit.parse (cached tables, nodes while reducing)": process_time(AFTER, args.runs)}
    for name, (wall, cpu) in rows.items():
        print(f"| {name} | {wall:.3f} | {cpu:.3f} |")
    (bw, bc), (aw, ac) = list(rows.values())[1:]
    print(f"| ratio before/after | {bw / aw:.2f} | {bc / ac:.2f} |")

    from mitlkit.logic.normal import to_nnf
    from mitlkit.logic.parser import parse
    from mitlkit.logic.semantics import evaluate
    from mitlkit.logic.words import LassoWord

    word = LassoWord.periodic([(0, ["p"])], [(1, ["p", "q"]), (2, [])], 2)
    texts = {
        "10,000 && chain": " && ".join(["p"] * 10_001),
        "5,000 p U p U ...": " U ".join(["p"] * 5_000),
        "3,000 X[0,1]": "X[0,1] " * 3_000 + "p",
        "600 parentheses": "(" * 600 + "p" + ")" * 600,
    }
    print("\n| formula | nodes | parse s | print s | NNF s | evaluate s |\n|---|---:|---:|---:|---:|---:|")
    for name, text in texts.items():
        box = {}
        t_parse = timed(lambda: box.setdefault("f", parse(text)))
        f = box["f"]
        print(f"| {name} | {f.size:,} | {t_parse:.3f} | {timed(lambda: str(f)):.3f} | "
              f"{timed(lambda: to_nnf(f)):.3f} | {timed(lambda: evaluate(f, word)):.3f} |")
    big = parse(" && ".join(f"F[{k},{k + 1}] (p{k} U q{k})" for k in range(240)))
    t_hash = timed(lambda: [hash(big) for _ in range(2_000)])
    print(f"\n2,000 hashes of a {big.size:,}-node formula: {t_hash * 1000:.2f} ms")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
