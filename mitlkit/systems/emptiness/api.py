"""The one-call API: `find_run` from a WTS and formulas or TBAs, `to_automaton`, `reachable_states`."""
from __future__ import annotations

from typing import Sequence

from ...automata.tba import TimedBuchiAutomaton
from ...budget import MemoryBudget
from ...errors import InputError, InternalCheckError, SearchBudgetExceeded
from ...logic.ast import Formula
from ..product import BuchiWTS, Projection
from ..run import Run, SearchResult
from ..wts import TransitionSystem
from .dispatch import search


def find_run(wts: TransitionSystem, formula_or_tba, *, projections: Sequence[Projection | None] | None = None,
             subset_letters: bool | Sequence[bool] = False, strategy: str = "first", time_scale: int | None = None,
             horizon_steps: int | None = None, horizon_time=None, max_states: int | None = None,
             memory: MemoryBudget | None = None, progress: bool = False, check: bool = True,
             engine: str = "auto", network: bool = False) -> Run | None:
    """A run of `wts` accepted by the automaton of each spec (formula text, `Formula` or TBA; a list
    for several at once, each with its own acceptance sets and projection), or None if none exists.

    The one-call form of `BuchiWTS(...)` then `search(...)` (the search's statistics are the run's
    `stats`; call `search` for those of an empty search).

    Examples:
        >>> from mitlkit.systems.wts import WTS, Transition
        >>> ts = WTS(("a", "b"), {"a"}, {"p"}, (("a", frozenset()), ("b", frozenset({"p"}))),
        ...          (Transition("a", "b", 1), Transition("b", "b", 1)))
        >>> [str(s) for s in find_run(ts, "F p").states]
        ['a', 'b', 'b']
        >>> find_run(ts, "G !p") is None
        True
    """
    specs = formula_or_tba if isinstance(formula_or_tba, (list, tuple)) else [formula_or_tba]
    if not specs:
        raise InputError("formula", "no formula or automaton given")
    if network:
        return _find_network_run(wts, specs, projections, subset_letters, time_scale,
                                 dict(strategy=strategy, horizon_steps=horizon_steps, horizon_time=horizon_time,
                                      max_states=max_states, memory=memory, progress=progress, check=check,
                                      engine=engine))
    automata, formulas = [], []
    for k, spec in enumerate(specs):
        tba, f = to_automaton(spec, where=f"formula[{k}]" if len(specs) > 1 else "formula")
        automata.append(tba)
        formulas.append(f)
    product = BuchiWTS(wts, automata, projections, subset_letters=subset_letters, time_scale=time_scale)
    return search(product, strategy=strategy, horizon_steps=horizon_steps, horizon_time=horizon_time,
                  max_states=max_states, memory=memory, progress=progress, formulas=formulas, check=check,
                  engine=engine).run


def _find_network_run(wts: TransitionSystem, specs, projections, subset_letters, time_scale,
                      options: dict) -> Run | None:
    if len(specs) != 1 or projections is not None or subset_letters is not False:
        raise InputError("network", "the network product takes one formula, the default projection and no "
                         "subset letters")
    return search_network(wts, specs[0], time_scale=time_scale, **options)[0].run


def search_network(wts: TransitionSystem, formula, *, time_scale: int | None = None,
                   **options) -> tuple[SearchResult, BuchiWTS]:
    """(search result, product) of the network product of `wts` and `formula` (text or `Formula`):
    `search(network_product(...), **options)` with the run unwrapped to `wts`'s states and its
    word re-checked against `formula` by the reference semantics (`InternalCheckError` if not)."""
    from ...automata.network import compile_network
    from ...logic.parser import parse
    from ...logic.semantics import evaluate
    from ..product.network import network_product, unwrap_run

    if isinstance(formula, str):
        formula = parse(formula)
    if not isinstance(formula, Formula):
        raise InputError("formula", f"the network product needs a formula, got {type(formula).__name__}")
    product = network_product(wts, compile_network(formula), time_scale=time_scale)
    found = search(product, formulas=[formula] + [None] * (len(product.tbas) - 1), **options)
    run = unwrap_run(found.run, wts)
    if run is not None and options.get("check", True) and not evaluate(formula, run.word):
        raise InternalCheckError(f"the witness word {run.word.to_json()} violates {formula}")
    return SearchResult(run, found.stats), product


def to_automaton(spec, where: str = "formula") -> tuple[TimedBuchiAutomaton, Formula | None]:
    """(TBA, formula or None) for a formula text, a `Formula` or a TBA."""
    if isinstance(spec, TimedBuchiAutomaton):
        return spec, None
    if isinstance(spec, str):
        from ...logic.parser import parse

        spec = parse(spec)
    if isinstance(spec, Formula):
        from ...automata.compile import compile_tba

        return compile_tba(spec), spec
    raise InputError(where, f"expected a formula or a TimedBuchiAutomaton, got {type(spec).__name__}")


def reachable_states(product: BuchiWTS, max_states: int | None = None, memory: MemoryBudget | None = None) -> int:
    """Number of reachable product states (an exhaustive breadth-first count; for benchmarks).

    Raises:
        SearchBudgetExceeded: more than `max_states` states (stats: {"states"}).
        MemoryBudgetExceeded: the process grew past `memory` (checked every 4,096 states).
    """
    seen = set(product.initial_codes())
    frontier = list(seen)
    succ = product.successor_function()
    while frontier:
        nxt = []
        for c in frontier:
            for t in succ(c):
                if t not in seen:
                    seen.add(t)
                    nxt.append(t)
                    if max_states is not None and len(seen) > max_states:
                        raise SearchBudgetExceeded(f"more than {max_states} reachable product states",
                                                   {"states": len(seen) - 1}, limit=max_states)
                    if memory is not None and not len(seen) & 4095:
                        memory.check(f"exploring {product.name}", {"states": len(seen)})
        frontier = nxt
    return len(seen)
