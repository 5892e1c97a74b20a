"""`mitlkit parse FORMULA [--nnf] [--json]`: check a formula and print it back."""
from __future__ import annotations

import argparse


def add_parser(sub) -> None:
    p = sub.add_parser("parse", help="parse a formula and print it back", description=__doc__)
    p.add_argument("formula", help="MITL formula, e.g. 'G[0,5] (p -> F[1,2] q)'")
    p.add_argument("--nnf", action="store_true", help="print the negation normal form")
    p.add_argument("--json", action="store_true", help="print the syntax tree as JSON")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from ..logic.parser import parse

    f = parse(args.formula)
    if args.nnf:
        from ..logic.limits import check_limits
        from ..logic.normal import to_nnf

        f = check_limits(to_nnf(f), "negation normal form")  # its tree can be exponentially larger
    if args.json:
        from ..logic.serialize import formula_to_json, json_text

        print(json_text({"formula": str(f), "tree": formula_to_json(f), "atoms": sorted(f.atoms()),
                         "largest_constant": str(f.largest_constant()), "denominator_lcm": f.denominator_lcm()},
                        indent=2))
    else:
        print(f)
    return 0
