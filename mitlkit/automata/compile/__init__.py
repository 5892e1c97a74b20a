"""MITL → timed Büchi automaton: the compositional construction of docs/compiler.md.

`compile_tba(formula)` accepts exactly the timed words (infinite, strictly increasing, diverging
timestamps; point-wise non-strict semantics of `mitlkit.logic.semantics`) that satisfy `formula` at
position 0, for every future MITL formula of the grammar. One module per step:

1. `normal`: the formula simplified, in negation normal form over `p, !p, &&, ||, X_I, U_I, R_I`,
   constants folded.
2. `skeletons`: each argument of a temporal operator is demanded through its *skeleton*, a positive
   Boolean combination of literals and obligations of its maximal temporal subformulas, expanded
   into a minimized DNF.
3. `product`: each distinct temporal subformula gets a component (`mitlkit.automata.components`);
   the TBA is their synchronous product, explored on the fly from the initial state (`bounds`
   holds the clock-interval arithmetic of its guards).
4. `reduce`: language-preserving reductions; a conjunction of temporal formulas over disjoint
   propositions is compiled cluster by cluster, each reduced, and the factors composed.
5. `build`: the `TimedBuchiAutomaton`, with names, a deterministic order and `meta`.

`effort` is the work budget of one compilation (locations, seconds, memory); `sizes` the sizes
known from a formula's constants before any exploration.
"""
from __future__ import annotations

from ...budget import MemoryBudget
from ...errors import MitlkitError
from ...logic.ast import Formula
from ...logic.limits import check_limits
from ..tba import TimedBuchiAutomaton
from .build import build
from .effort import Effort
from .normal import prepare
from .product import Product
from .reduce import ReducibleAutomaton, compose

__all__ = ["compile_tba", "prepare", "MAX_LOCATIONS", "MAX_SECONDS"]

#: default bound on product locations explored before giving up with `CompileBudgetExceeded`
MAX_LOCATIONS = 200_000
#: default wall-clock budget of one flat compilation before `CompileTimeExceeded` (the CLI's default too)
MAX_SECONDS = 20.0


def compile_tba(formula: Formula | str, *, name: str = "A", reduce: bool = True,
                max_locations: int = MAX_LOCATIONS, max_seconds: float | None = MAX_SECONDS,
                memory: MemoryBudget | None = None, _max_groups: int | None = None) -> TimedBuchiAutomaton:
    """The timed Büchi automaton accepting exactly the timed words that satisfy `formula`.

    `formula` is a `Formula` or formula text. The automaton is edge-labelled (see
    `mitlkit.automata.tba`); `tba.to_location_labelled()` gives the paper's location-labelled form.
    `reduce=False` skips the language-preserving reductions (for inspection and tests).
    The work is bounded by default, as on the command line: `max_locations` explored product
    locations (`MAX_LOCATIONS`, 200,000; a component whose group count alone exceeds it is refused
    before any exploration) and `max_seconds` of wall time (`MAX_SECONDS`, 20 s), and optionally by
    the resident `memory`. Pass `max_seconds=None` for an unbounded compile (and a large
    `max_locations`). The product is exponential in the number of temporal subformulas in the worst
    case; `compile_network` gives the same language as a network of components, in size linear in
    the formula, and never builds the product: the budget errors suggest it.
    `_max_groups` caps the number of groups per component below the proven bound: the automaton is
    then incomplete in general; it exists only so that tests can show the bounds are needed.

    Raises
    ------
    CompileBudgetExceeded
        (a `MitlkitError`, exit 2 on the command line) when the product exceeds `max_locations`;
        `CompileTimeExceeded`, a subclass, past `max_seconds`; `MemoryBudgetExceeded` past `memory`.
        The message names the budget and suggests `compile_network`.

    Examples
    --------
    >>> compile_tba("F[1,2] green").stats()["locations"]
    2
    """
    if isinstance(formula, str):
        from ...logic.parser import parse

        formula = parse(formula)
    if not isinstance(formula, Formula):
        raise MitlkitError(f"compile_tba needs a formula, got {type(formula).__name__}")
    check_limits(formula)  # the limits parse enforces, for formulas built in Python
    nnf = prepare(formula)
    effort = Effort(max_locations, max_seconds, memory, str(formula),
                    "; the network of components does not build this product (compile_network, or "
                    "mitlkit compile --to tchecker|uppaal|dot|json without --flat)")
    product = Product(nnf, _max_groups, effort)
    if reduce and len(product.clusters) > 1 and product.independent():
        start = product.initial()
        assert start is not None, "an independent product has an initial state"
        parts = []
        for k in range(len(product.clusters)):
            states, edges = product.cluster_states(k, start[1 + k])
            names = {i: product.describe_cluster(k, s) for i, s in enumerate(states)}
            part = ReducibleAutomaton(len(states), edges, {0}, product.cluster_acceptance(k, states), names)
            part.reduce(effort)
            parts.append(part)
        auto = compose(parts, effort)
    else:
        states, raw, init = product.explore()
        acceptance = product.accepting_sets(states)
        names = {i: product.describe(s) for i, s in enumerate(states)}
        auto = ReducibleAutomaton(len(states), raw, {init} if init is not None else set(), acceptance, names)
        if reduce:
            auto.reduce(effort)
    return build(auto, formula, nnf, product.clock_roles(), name, product.scale)
