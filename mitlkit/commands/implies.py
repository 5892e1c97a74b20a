"""`mitlkit implies A B`: exit 0 iff every timed word satisfying A satisfies B (`A && !B` has no model).

Otherwise exit 1 with a counterexample: a lasso timed word satisfying A and violating B, checked
by the reference semantics. Dense time, exact (docs/satisfiability.md); exit 2 on bad input or an
exhausted budget.
"""
from __future__ import annotations

import argparse

from .sat import add_search_options


def add_parser(sub) -> None:
    p = sub.add_parser("implies", help="decide whether one formula implies another (dense time)",
                       description=__doc__)
    p.add_argument("a", metavar="A", help="the premise, e.g. 'G (p -> F[0,1] q)'")
    p.add_argument("b", metavar="B", help="the conclusion, e.g. 'G (p -> F[0,2] q)'")
    add_search_options(p)
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from ..errors import MitlSyntaxError
    from ..logic.ast import And, Not
    from ..logic.parser import parse
    from .sat import report, search

    parts = []
    for name, text in (("A", args.a), ("B", args.b)):
        try:
            parts.append(parse(text))
        except MitlSyntaxError as e:
            e.message = f"{name}: {e.message}"
            raise
    a, b = parts
    result = search(args, And(a, Not(b)), (("A", args.a), ("B", args.b)))
    verdict = f"{a} {'does not imply' if result.satisfiable else 'implies'} {b}"
    report(args, result, verdict, "counterexample", {"a": str(a), "b": str(b), "implies": not result.satisfiable})
    return 1 if result.satisfiable else 0

