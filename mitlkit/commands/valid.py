"""`mitlkit valid FORMULA`: exit 0 iff every timed word satisfies the formula (`!FORMULA` has no model).

Otherwise exit 1 with a counterexample: a lasso timed word violating the formula, checked by the
reference semantics. Dense time, exact (docs/satisfiability.md); exit 2 on bad input or an
exhausted budget.
"""
from __future__ import annotations

import argparse

from .sat import add_search_options


def add_parser(sub) -> None:
    p = sub.add_parser("valid", help="decide whether every timed word satisfies a formula (dense time)",
                       description=__doc__)
    p.add_argument("formula", help="MITL formula, e.g. 'G p -> F p'")
    add_search_options(p)
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from ..logic.ast import Not
    from ..logic.parser import parse
    from .sat import report, search

    formula = parse(args.formula)
    result = search(args, Not(formula), (("", args.formula),))
    verdict = f"{formula} is {'not valid' if result.satisfiable else 'valid'}"
    report(args, result, verdict, "counterexample", {"formula": str(formula), "valid": not result.satisfiable})
    return 1 if result.satisfiable else 0
