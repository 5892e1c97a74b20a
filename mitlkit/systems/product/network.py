"""The Büchi WTS of a WTS and a *network* of components (docs/compiler.md §13), on the fly.

`compile_network(φ)` gives one TBA per temporal subformula over the propositions and obligation
bits; a word satisfies φ iff some valuation of the bits at each position makes every component
accept. The product with a WTS T is therefore the multi-automaton `BuchiWTS` of the components
over `BitGuessingTS(T, net)`: T whose state at each position also carries the valuation of the
bits guessed for that position (`(s, B)`, labelled `L(s) ∪ B`). Nothing else is new: the
components' integer clock tables, the search, the generalized Büchi condition (one acceptance set
per Büchi component) and the witness re-check are those of `BuchiWTS`; only the reachable
combinations (WTS state, bits, component locations, clocks) are ever built, never the flat TBA.

Why it is exact: a component reads `o_ψ` iff ψ is raised at that position, so the runs of the
product are the WTS runs paired with the network's runs on their words (the bits are projected
away by `unwrap_run`). The guess is free (2^bits successors per WTS transition); combinations
that some component cannot read die at once.
"""
from __future__ import annotations

from dataclasses import replace
from itertools import combinations
from typing import Hashable, Iterable

from ...automata.network import Network
from ...automata.tba import Edge, TimedBuchiAutomaton
from ...errors import InputError
from ..run import Run
from ..wts import TransitionSystem
from .buchi_wts import BuchiWTS

__all__ = ["BitGuessingTS", "network_product", "unwrap_run"]

_TRUE = TimedBuchiAutomaton(("q0",), frozenset({"q0"}), (), (Edge("q0", "q0"),), name="True")


class BitGuessingTS:
    """`ts` with a guessed valuation of `bits` at every position: states `(s, B)`, `B` a frozenset
    of bits, labelled `(L(s) - bits) ∪ B` (a WTS proposition named like a bit is hidden from the
    components; the formula never reads it)."""

    def __init__(self, ts: TransitionSystem, bits: Iterable[str]):
        self.ts = ts
        self.bits = frozenset(bits)
        names = sorted(self.bits)
        self.valuations = tuple(frozenset(c) for r in range(len(names) + 1) for c in combinations(names, r))
        self.name = getattr(ts, "name", "T")
        weights = getattr(ts, "weights", None)
        if callable(weights):
            self.weights = weights

    def initial_states(self) -> list[Hashable]:
        return [(s, b) for s in self.ts.initial_states() for b in self.valuations]

    def label(self, state: Hashable) -> frozenset[str]:
        s, b = state
        return (frozenset(self.ts.label(s)) - self.bits) | b

    def successors(self, state: Hashable) -> list[tuple[object, Hashable, object]]:
        s, _ = state
        return [(a, (t, b), w) for a, t, w in self.ts.successors(s) for b in self.valuations]


def network_product(ts: TransitionSystem, net: Network, *, time_scale: int | None = None) -> BuchiWTS:
    """The Büchi WTS `T ⊗ N` of `ts` and the network `net` (see the module docstring).

    Examples:
        >>> from mitlkit.automata.network import compile_network
        >>> from mitlkit.systems.wts import WTS, Transition
        >>> from mitlkit.systems.emptiness import search
        >>> ts = WTS(("a", "b"), {"a"}, {"p"}, (("a", frozenset()), ("b", frozenset({"p"}))),
        ...          (Transition("a", "b", 1), Transition("b", "a", 1)))
        >>> product = network_product(ts, compile_network("G F[0,2] p"))
        >>> [str(s) for s in unwrap_run(search(product).run, ts).states]
        ['a', 'b']
    """
    if not isinstance(net, Network):
        raise InputError("network", f"expected a Network, got {type(net).__name__}")
    components = net.components or (_TRUE,)  # a network without components (`true`) accepts every word
    return BuchiWTS(BitGuessingTS(ts, (b for b, _ in net.bits)), components, time_scale=time_scale,
                    name=f"{getattr(ts, 'name', 'T')}⊗{net.name}")


def unwrap_run(run: Run | None, ts: TransitionSystem) -> Run | None:
    """The run of `network_product(ts, net)` as a run of `ts`: states without the guessed bits and
    `word` the word of `ts`'s labels (`automaton_words` keep the bits the components read)."""
    if run is None:
        return None
    from ...logic.words import LassoWord

    states = tuple(s for s, _ in run.states)
    m = run.loop_start
    entries = [(t, frozenset(ts.label(s))) for t, s in zip(run.times, states)]
    word = LassoWord(tuple(entries[:m]), tuple(entries[m:]), run.period)
    return replace(run, prefix=tuple((s[0], a) for s, a in run.prefix), cycle=tuple((s[0], a) for s, a in run.cycle),
                   states=states, word=word)
