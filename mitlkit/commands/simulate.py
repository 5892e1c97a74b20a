"""`mitlkit simulate SCENARIO --plan PLAN.json [--periods K] [--plot FILE] [--samples K] [--json]`: lift a
plan to feedback laws, simulate the coupled system and check it.

A plan whose runs end in a cycle of the product WTS (loop kind "wts-cycle" or "wts-self-loop") is
simulated over its prefix and K periods of the cycle (--periods, default 3), and every agent's
sampled lasso word is checked against its formula; a horizon-closure plan over its planned steps.

Exit 0 when every check passes (each agent in its planned cell at every kδt, ||v_i|| ≤ v_max, the
sampled service words satisfy the formulas), 1 when one fails (the agent, step and check are
named), 2 on bad input (a plan that does not match the scenario, or whose steps are not transitions
of the product WTS unless --no-validate).
"""
from __future__ import annotations

import argparse

from ..errors import InputError, SizeBudgetExceeded
from .options import add_plot_options, check_plot_file, input_file


def add_parser(sub) -> None:
    p = sub.add_parser("simulate", help="simulate a plan's feedback laws on the coupled system and check them",
                       description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("scenario", type=input_file, help="scenario TOML file")
    p.add_argument("--plan", required=True, type=input_file, help="plan JSON written by `mitlkit plan`")
    add_plot_options(p)
    p.add_argument("--periods", type=int, default=3, metavar="K",
                   help="periods of a cycle plan's cycle simulated after its prefix (default 3)")
    p.add_argument("--samples", type=int, default=0, metavar="K",
                   help="K > 0: also start from the 2^n corners of the initial cells and from K random points in them "
                        "(default 0: only the scenario's initial positions)")
    p.add_argument("--seed", type=int, default=0, help="seed of the random initial points (default 0)")
    p.add_argument("--grid", type=int, default=20,
                   help="input-check points per step (default 20; start states × (grid + 1) <= 10^7)")
    p.add_argument("--no-validate", action="store_true",
                   help="simulate even steps that are not product-WTS transitions (the checks then fail)")
    p.add_argument("--json", action="store_true", help="print the report as JSON")
    p.set_defaults(run=run)


#: at most this many states per step are integrated and checked: (1 + 2^n + K) starts × (grid + 1)
MAX_POINTS_PER_STEP = 10**7
#: at most this many periods of a cycle plan are simulated
MAX_PERIODS = 10_000


def _check_size(args: argparse.Namespace, dimension: int) -> None:
    """Refuse, before any work, options whose simulation would not end in reasonable time or memory."""
    if args.periods > MAX_PERIODS:
        raise SizeBudgetExceeded("--periods", f"{args.periods} periods exceed the budget of {MAX_PERIODS}",
                                 {"periods": args.periods}, limit=MAX_PERIODS, bound="periods")
    starts = 1 + (2 ** dimension + args.samples if args.samples else 0)
    points = starts * (args.grid + 1)
    if points > MAX_POINTS_PER_STEP:
        raise SizeBudgetExceeded("--samples/--grid", f"{starts} start state{'s' if starts != 1 else ''} × {args.grid + 1} check points = "
                                 f"{points} states per step exceed the budget of {MAX_POINTS_PER_STEP}",
                                 {"starts": starts, "grid": args.grid}, limit=MAX_POINTS_PER_STEP, bound="points")


def run(args: argparse.Namespace) -> int:
    import json

    from ..abstraction.abstraction import Abstraction
    from ..control.simulate import simulate_plan

    if args.samples < 0:
        raise InputError("--samples", f"must be >= 0, got {args.samples}")
    if args.periods < 1:
        raise InputError("--periods", f"must be a positive integer, got {args.periods}")
    if args.grid < 1:
        raise InputError("--grid", f"must be >= 1, got {args.grid}")
    if args.plot is not None:
        check_plot_file(args.plot)
    from ..scenario import load_scenario

    scenario = load_scenario(args.scenario)
    _check_size(args, scenario.dimension)
    ab = Abstraction(scenario)
    report = simulate_plan(scenario, args.plan, samples=args.samples, periods=args.periods, seed=args.seed, abstraction=ab,
                           source=args.plan, validate=not args.no_validate, grid=args.grid)
    if args.plot:
        from ..control.plot import plot_simulation

        plot_simulation(scenario, report, args.plot, abstraction=ab, reachable=not args.no_reachable)
    if args.json:
        out = report.to_json()
        if args.plot:
            out["plot"] = args.plot
        print(json.dumps(out, indent=2))
    else:
        print(report.summary())
        if args.plot:
            print(f"plot written to {args.plot}")
    return 0 if report.ok else 1
