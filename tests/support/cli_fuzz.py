"""Random hostile command lines for the whole CLI (test support: `tests/cli/test_cli_fuzz.py` and
`benchmarks/fuzz_cli.py` draw from here).

`random_case(rng, folder)` draws one command line — a random formula with extreme constants, a
random WTS or word file, a mutated scenario from `examples/`, a hostile output path — writing the
files it needs into `folder`, with small budgets (`--max-states`, `--max-memory`,
`--max-seconds`) so that every case is quick whatever it asks. `run_case(argv)` runs it in
process through `mitlkit.cli.main` and returns what the property needs: the exit code, standard
error, the seconds it took and the exception that escaped `main`, if any (a bug).
"""
from __future__ import annotations

import contextlib
import io
import json
import os
import random
import stat
import time
import traceback
from dataclasses import dataclass
from pathlib import Path

from mitlkit.cli import main
from tests.support.paths import EXAMPLES

#: interval ends, times and weights at and past every bound (magnitude 10^12, 10^6 ticks per unit)
CONSTANTS = ["0", "1", "2", "3", "0.5", "1/3", "2.5", "10", "1e12", "999999999999", "1000000000001", "1e13",
             "1e999", "1e1000", "1e-6", "0.000001", "1e-7", "1e-300", "1/1000000", "1/1000001", "1/999983",
             "1/999979", "999999999999.999999", "9223372036854775808", "007", ".5", "7.", "1E+3", "0e999999"]
ATOMS = ["p", "q", "green", "a", "b"]
UNARY = ["!", "X", "F", "G"]
BINARY = ["&&", "||", "->", "<->", "U", "R"]
BUDGET = ["--max-states", "2000", "--max-memory", "2G"]
FORMATS = ["text", "json", "uppaal", "tchecker", "dot"]


#: ends within the bounds, so that most cases reach the engines
SMALL = ["0", "1", "2", "3", "0.5", "1/3", "1.5", "4", "5", "10"]


def constant(rng: random.Random) -> str:
    r = rng.random()
    if r < 0.6:
        return rng.choice(SMALL)
    return rng.choice(CONSTANTS) if r < 0.9 else str(rng.randint(0, 10**rng.randint(1, 15)))


def interval(rng: random.Random) -> str:
    if rng.random() < 0.3:
        return ""
    lo, hi = constant(rng), constant(rng) if rng.random() < 0.85 else "inf"
    return f"{rng.choice('[(')}{lo},{hi}{')' if hi == 'inf' else rng.choice('])')}"


def formula(rng: random.Random, size: int = 3, atoms: list[str] = ATOMS) -> str:
    """A formula text of about `size` operators over `atoms`, with extreme constants (and now and
    then a typo)."""
    if size <= 0 or rng.random() < 0.2:
        text = rng.choice(atoms + ["true", "false"])
    elif rng.random() < 0.45:
        op = rng.choice(UNARY)
        text = f"{op}{interval(rng) if op != '!' else ''} {formula(rng, size - 1, atoms)}"
    else:
        op = rng.choice(BINARY)
        text = (f"({formula(rng, size // 2, atoms)}) {op}{interval(rng) if op in 'UR' else ''} "
                f"({formula(rng, size // 2, atoms)})")
    if rng.random() < 0.03:  # a typo: a character dropped or doubled
        k = rng.randrange(len(text))
        text = text[:k] + text[k + 1:] if rng.random() < 0.5 else text[:k] + text[k] + text[k:]
    return text


def number(rng: random.Random) -> object:
    """A JSON number or exact string from `CONSTANTS`, or something that is no number at all."""
    c = constant(rng)
    r = rng.random()
    if r < 0.5:
        return c
    if r < 0.95:
        try:
            return json.loads(c) if "/" not in c else c
        except ValueError:
            return c
    return rng.choice([None, True, [], {}, "x", -1, "-1/2"])


def wts_file(rng: random.Random, folder: Path) -> Path:
    n = rng.randint(1, 4)
    states = [f"s{i}" for i in range(n)]
    trans = [{"source": s, "target": t, "weight": number(rng) if rng.random() < 0.5 else rng.choice([1, 0.5, 2])}
             for s in states for t in rng.sample(states, rng.randint(1, n))]
    obj = {"states": states, "initial": ["s0"],
           "labels": {s: [a for a in ATOMS if rng.random() < 0.4] for s in states}, "transitions": trans}
    p = folder / f"wts{rng.randrange(10**9)}.json"
    p.write_text(json.dumps(obj))
    return p


def word_file(rng: random.Random, folder: Path) -> Path:
    t = 0.0
    prefix, loop = [], []
    for part in (prefix, loop):
        for _ in range(rng.randint(0 if part is prefix else 1, 3)):
            t += rng.choice([0.5, 1, 3, 1e-6, 1e6])
            part.append([number(rng) if rng.random() < 0.2 else t, [a for a in ATOMS if rng.random() < 0.4]])
    obj = {"prefix": prefix, "loop": loop, "shift": number(rng) if rng.random() < 0.4 else t + 1}
    p = folder / f"word{rng.randrange(10**9)}.json"
    p.write_text(json.dumps(obj))
    return p


def scenario_file(rng: random.Random, folder: Path) -> Path:
    """examples/tiny.toml with a formula replaced by a random one and a few numbers by hostile ones."""
    lines = (EXAMPLES / "tiny.toml").read_text().splitlines()
    for k, line in enumerate(lines):
        key = line.split("=")[0].strip()
        if key == "formula" and rng.random() < 0.5:
            service = line.rstrip().rstrip('"').split()[-1]  # the agent's own: the old formula's atom
            lines[k] = f'formula = "{formula(rng, 2, [service])}"'
        elif key in ("v_max", "lambda", "d_max", "dt", "horizon") and rng.random() < 0.15:
            c = constant(rng)
            lines[k] = f"{key} = {c if not c.startswith(('.', '0e', '1/')) and '/' not in c else repr(c)}"
    p = folder / f"s{rng.randrange(10**9)}.toml"
    p.write_text("\n".join(lines) + "\n")
    return p


def output_path(rng: random.Random, folder: Path, directory: bool = False) -> str:
    """A fresh name, or a hostile one: too long, '-', a directory, a file, a device copy, a link loop."""
    r = rng.random()
    fresh = str(folder / f"out{rng.randrange(10**9)}")
    if r < 0.7:
        return fresh
    choices = [str(folder / ("x" * 300)), "-", str(folder), str(folder / "afile"), str(folder / "afile" / "d"),
               str(folder / "loop"), str(folder / "null")]
    return rng.choice(choices)


def prepare(folder: Path) -> None:
    """The fixed hostile objects `output_path` may name: a file, a link loop, a copy of /dev/null."""
    (folder / "afile").write_text("x")
    if not os.path.lexists(folder / "loop"):
        os.symlink(folder / "loop", folder / "loop")
    if not os.path.lexists(folder / "null"):
        try:
            os.mknod(folder / "null", 0o666 | stat.S_IFCHR, os.stat("/dev/null").st_rdev)
        except OSError:  # not root: a regular file stands in
            (folder / "null").write_text("")


def random_case(rng: random.Random, folder: Path) -> list[str]:
    """One command line of any command, with its files written into `folder`."""
    command = rng.choices(["parse", "eval", "compile", "check", "plan", "abstract"], [2, 3, 3, 4, 1, 1])[0]
    f = formula(rng, rng.randint(0, 4))
    if command == "parse":
        return ["parse", f, *rng.sample(["--nnf", "--json"], rng.randint(0, 2))]
    if command == "eval":
        argv = ["eval", f, "--word", str(word_file(rng, folder))]
        if rng.random() < 0.5:
            argv += ["--engine", "automaton", *BUDGET]
        return argv
    if command == "compile":
        argv = ["compile", f, "--to", rng.choice(FORMATS), "--max-locations", "2000", "--max-seconds", "2"]
        if rng.random() < 0.3:
            argv.append("--flat")
        if rng.random() < 0.5:
            argv += ["-o", output_path(rng, folder)]
        return argv
    if command == "check":
        argv = ["check", "--wts", str(wts_file(rng, folder)) if rng.random() < 0.7 else str(EXAMPLES / "wts_example.json"),
                f, *BUDGET]
        argv += rng.sample(["--subset-letters", "--flat", "--witness", "--json"], rng.randint(0, 2))
        order = rng.choice([None, "--least-time", "--fewest-steps"])
        if order:
            argv.append(order)
        if rng.random() < 0.2:
            argv += ["--to", rng.choice(FORMATS[1:]), "-o", output_path(rng, folder)]
        return argv
    if command == "plan":
        return ["plan", str(scenario_file(rng, folder)), "-o", output_path(rng, folder, directory=True),
                "--no-progress", "--executor", "serial", *BUDGET]
    argv = ["abstract", str(scenario_file(rng, folder)), "--steps", str(rng.randint(0, 3)), "--executor", "serial",
            *BUDGET]
    if rng.random() < 0.4:
        argv += ["--to", rng.choice(FORMATS[1:]), "-o", output_path(rng, folder, directory=True)]
    return argv


@dataclass(frozen=True)
class Outcome:
    """What one case did: exit code (None when an exception escaped `main`), standard error, seconds."""

    argv: tuple[str, ...]
    code: int | None
    stderr: str
    seconds: float
    escaped: str = ""  # the traceback of an exception that escaped `main` (a bug)

    def problem(self, max_seconds: float) -> str:
        """Why this outcome breaks the property (exit 0/1/2, one clean line, in time), or ""."""
        if self.escaped:
            return f"an exception escaped main:\n{self.escaped}"
        if self.code not in (0, 1, 2):
            return f"exit code {self.code}"
        if "Traceback" in self.stderr:
            return f"a traceback on stderr:\n{self.stderr}"
        lines = self.stderr.splitlines()
        if self.code == 2 and sum(line.startswith("mitlkit: error: ") for line in lines) != 1:
            return f"exit 2 without one error line: {self.stderr!r}"
        if any(not line.startswith(("mitlkit: ", "  ")) for line in lines):  # notes, the error, its caret
            return f"a stray line on stderr: {self.stderr!r}"
        if self.seconds > max_seconds:
            return f"took {self.seconds:.1f} s (budget {max_seconds} s)"
        return ""


def run_case(argv: list[str]) -> Outcome:
    """Run `mitlkit argv` in this process, standard output and error captured."""
    out, err = io.StringIO(), io.StringIO()
    start = time.perf_counter()
    escaped = ""
    code: int | None = None
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = main(argv)
        except SystemExit as e:  # argparse usage errors exit 2 through SystemExit
            code = e.code if isinstance(e.code, int) else 2
        except Exception:  # noqa: BLE001 - the property: nothing but SystemExit may escape
            escaped = traceback.format_exc()
    return Outcome(tuple(argv), code, err.getvalue(), time.perf_counter() - start, escaped)
