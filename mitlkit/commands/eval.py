"""`mitlkit eval FORMULA --word FILE [--position i] [--engine semantics|automaton]`: exit 0 iff satisfied.

The automaton engine explores a configuration graph that grows with the formula's interval ends
over the word's period (`F[0,10^12] p` on a word of period 3 has ~10^11 clock values to tell
apart): `--max-states N` and `--max-memory SIZE` stop it cleanly (exit 2, with the statistics)."""
from __future__ import annotations

import argparse

from ..errors import InputError
from .options import input_file

ENGINES = ("semantics", "automaton")


def add_parser(sub) -> None:
    p = sub.add_parser("eval", help="decide whether a lasso timed word satisfies a formula", description=__doc__)
    p.add_argument("formula")
    p.add_argument("--word", required=True, metavar="FILE", type=input_file,
                   help='lasso timed word, JSON or TOML: {"prefix": [[t, [props]], ...], "loop": [[t, [props]], ...], '
                        '"shift": P} (times are numbers or exact strings like "1/3")')
    p.add_argument("--position", type=int, default=0, metavar="I", help="position to evaluate at (default 0)")
    p.add_argument("--engine", choices=ENGINES, default="semantics",
                   help="reference semantics, or acceptance by the compiled TBA (position 0 only)")
    p.add_argument("--max-states", type=int, metavar="N",
                   help="with --engine automaton: stop (exit 2) after storing N configurations")
    p.add_argument("--max-memory", metavar="SIZE",
                   help="with --engine automaton: stop (exit 2) when the process grows past SIZE of resident "
                        "memory (e.g. 512M, 4G; default: half the machine's memory)")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from ..logic.parser import parse
    from ..logic.semantics import evaluate
    from ..logic.words import LassoWord

    if args.engine != "automaton":
        for option, value in (("--max-states", args.max_states), ("--max-memory", args.max_memory)):
            if value is not None:
                raise InputError(option, "budgets the automaton engine only; give --engine automaton")
    if args.max_states is not None and args.max_states < 1:
        raise InputError("--max-states", f"must be a positive integer, got {args.max_states}")
    f = parse(args.formula)
    word = LassoWord.load(args.word)
    if args.position < 0:
        raise InputError("--position", "must be a non-negative integer")
    if args.engine == "automaton":
        if args.position != 0:
            raise InputError("--position", "the automaton engine decides position 0 only")
        from ..automata.compile import compile_tba
        from ..budget import MemoryBudget

        memory = MemoryBudget.from_option(args.max_memory)
        result = compile_tba(f).accepts(word, max_configurations=args.max_states, memory=memory)
    else:
        result = evaluate(f, word, args.position)
    print("satisfied" if result else "not satisfied")
    return 0 if result else 1
