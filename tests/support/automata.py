"""Reference constructions on automata and formulas for the tests (test support, not the package)."""
from __future__ import annotations

from mitlkit.automata.tba import Edge, TimedBuchiAutomaton
from mitlkit.logic.ast import Formula, Temporal


def degeneralize(tba: TimedBuchiAutomaton) -> TimedBuchiAutomaton:
    """An equivalent automaton with at most one acceptance set (counter construction)."""
    k = len(tba.acceptance)
    if k <= 1:
        return tba
    sets = tba.acceptance

    def name(q: str, i: int) -> str:
        return f"{q}#{i}"

    def advance(q: str, i: int) -> int:
        # level i waits for set i; entering a location of set i moves to level i+1 (mod k)
        while i < k and q in sets[i]:
            i += 1
        return i

    locations, edges = [], []
    for q in tba.locations:
        for i in range(k + 1):
            locations.append(name(q, i))
    for e in tba.edges:
        for i in range(k + 1):
            start = 0 if i == k else i
            j = advance(e.target, start)
            edges.append(Edge(name(e.source, i), name(e.target, j), e.positive, e.negative, e.constraints, e.resets))
    initial = {name(q, advance(q, 0)) for q in tba.initial}
    inv = {name(q, i): cs for q, cs in tba.invariants for i in range(k + 1)}
    return trim(TimedBuchiAutomaton(
        tuple(locations), frozenset(initial), tba.clocks, tuple(edges), tba.ap,
        (frozenset(name(q, k) for q in tba.locations),), tuple(inv.items()), tba.name, tba.meta,
    ))


def trim(tba: TimedBuchiAutomaton) -> TimedBuchiAutomaton:
    """Drop locations unreachable from the initial ones (by the edge graph, ignoring clocks)."""
    seen = set(tba.initial)
    stack = list(tba.initial)
    while stack:
        q = stack.pop()
        for e in tba.out_edges(q):
            if e.target not in seen:
                seen.add(e.target)
                stack.append(e.target)
    if len(seen) == len(tba.locations):
        return tba
    return TimedBuchiAutomaton(
        tuple(q for q in tba.locations if q in seen), tba.initial, tba.clocks,
        tuple(e for e in tba.edges if e.source in seen), tba.ap,
        tuple(a & seen for a in tba.acceptance), tuple((q, cs) for q, cs in tba.invariants if q in seen),
        tba.name, tba.meta,
    )


def temporal_depth(f: Formula) -> int:
    """Temporal operators on the longest root-to-leaf path of `f`."""
    return f.fold(lambda g, below: (1 if isinstance(g, Temporal) else 0) + max(below, default=0))
