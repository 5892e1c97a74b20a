"""The explicit reachable Büchi WTS (`BuchiWTSGraph`), its edges, JSON form, and the exploration
that builds it from an on-the-fly `BuchiWTS`."""
from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from typing import TYPE_CHECKING

from ...errors import InputError, SearchBudgetExceeded
from ...logic.words import fraction_to_json
from ..wts import WTS, Transition
from .discrete import INF, ProductState

if TYPE_CHECKING:
    from ...budget import MemoryBudget
    from .buchi_wts import BuchiWTS

@dataclass(frozen=True, order=True)
class GraphEdge:
    """One edge of an explicit Büchi WTS: state names, exact unscaled weight, WTS action."""

    source: str
    target: str
    weight: Fraction
    action: object = None


@dataclass(frozen=True)
class BuchiWTSGraph:
    """The explicit reachable Büchi WTS, for exporters and inspection (immutable).

    Fields (the interface of `mitlkit.exporters.model`): `states` (unique readable names such as
    "s0|q1,c=3/2", in breadth-first order from the initial states), `product_states` (the decoded
    `(s, ((q, ν), ...))` per name, same order), `initial` (names), `edges` (`GraphEdge`s: source and
    target names, exact unscaled weight, WTS action), `labels` ((name, L(s)) pairs; also `label(name)`),
    `acceptance` (one frozenset of names per product acceptance set, automaton by automaton; the
    empty tuple means every infinite run accepts), `automata` (automaton names), `clocks` (clock
    names per automaton), `ap`, `time_scale` (clock values are unscaled; times this scale they are
    the integers the search used; ∞ is `INF`), `name`.
    """

    states: tuple[str, ...]
    product_states: tuple[ProductState, ...]
    initial: frozenset[str]
    edges: tuple[GraphEdge, ...]
    labels: tuple[tuple[str, frozenset[str]], ...]
    acceptance: tuple[frozenset[str], ...]
    automata: tuple[str, ...]
    clocks: tuple[tuple[str, ...], ...]
    ap: frozenset[str]
    time_scale: int
    name: str = "T⊗A"

    def label(self, state: str) -> frozenset[str]:
        cache = self.__dict__.get("_labels")
        if cache is None:
            cache = dict(self.labels)
            self.__dict__["_labels"] = cache
        return cache[state]

    def weights(self) -> tuple[Fraction, ...]:
        return tuple(e.weight for e in self.edges)

    def to_json(self) -> dict:
        """A JSON-ready dict (weights as exact numbers/strings "p/q", ∞ clocks as "inf")."""
        def val(v):
            return "inf" if v == INF else fraction_to_json(v)

        return {
            "name": self.name,
            "time_scale": self.time_scale,
            "automata": list(self.automata),
            "clocks": [list(c) for c in self.clocks],
            "ap": sorted(self.ap),
            "states": [
                {"name": n, "wts_state": str(st[0]),
                 "automata": [{"location": q, "clocks": [val(v) for v in nu]} for q, nu in st[1]],
                 "label": sorted(lab)}
                for n, st, (_, lab) in zip(self.states, self.product_states, self.labels)
            ],
            "initial": sorted(self.initial),
            "edges": [{"source": e.source, "target": e.target, "weight": fraction_to_json(e.weight),
                       **({"action": str(e.action)} if e.action is not None else {})} for e in self.edges],
            "acceptance": [sorted(acc) for acc in self.acceptance],
        }

    def to_wts(self):
        """The graph as a plain `WTS` over the state names, forgetting acceptance."""
        return WTS(self.states, self.initial, self.ap, self.labels,
                   tuple(Transition(e.source, e.target, e.weight, None if e.action is None else str(e.action)) for e in self.edges),
                   self.name)


def explore_graph(product: BuchiWTS, max_states: int | None = None,
                  memory: MemoryBudget | None = None) -> BuchiWTSGraph:
    """The reachable part of `product` as an explicit `BuchiWTSGraph` (breadth-first ids).

    Raises:
        SearchBudgetExceeded: more than `max_states` reachable product states.
        MemoryBudgetExceeded: the process grew past `memory` (checked every 4,096 states).
        InputError: two WTS states print the same (the graph names states by `str`).
    """
    ids: dict[int, int] = {}
    order: list[int] = []
    for c in product.initial_codes():
        if c not in ids:
            ids[c] = len(order)
            order.append(c)
    edges = []
    k = 0
    while k < len(order):
        c = order[k]
        k += 1
        if memory is not None and not k & 4095:
            memory.check(f"exploring {product.name}", {"states": len(order), "transitions": len(edges)})
        for c2 in dict.fromkeys(product.successor_codes(c)):
            if c2 not in ids:
                if max_states is not None and len(order) >= max_states:
                    raise SearchBudgetExceeded(
                        f"exploring {product.name}: more than {max_states} reachable product states "
                        f"(raise --max-states)", {"states": len(order), "transitions": len(edges)}, limit=max_states)
                ids[c2] = len(order)
                order.append(c2)
            for action, w in product.steps(c, c2):
                edges.append((ids[c], ids[c2], Fraction(w, product.scale), action))
    names = [product.state_name(c) for c in order]
    if len(set(names)) != len(names):
        raise InputError("wts", "two WTS states print the same; explicit export needs distinct str(state)")
    masks = [product.acceptance_mask(c) for c in order]
    nsets = product.full_mask.bit_length()
    acceptance = tuple(frozenset(names[i] for i, m in enumerate(masks) if m >> j & 1) for j in range(nsets))
    return BuchiWTSGraph(
        states=tuple(names),
        product_states=tuple(product.decode(c) for c in order),
        initial=frozenset(names[ids[c]] for c in product.initial_codes()),
        edges=tuple(GraphEdge(names[a], names[b], w, act) for a, b, w, act in edges),
        labels=tuple((n, product.label(c)) for n, c in zip(names, order)),
        acceptance=acceptance,
        automata=tuple(a.name for a in product.tbas),
        clocks=tuple(tuple(a.clocks) for a in product.tbas),
        ap=frozenset(getattr(product.ts, "ap", frozenset())) | frozenset().union(*(a.ap for a in product.tbas)),
        time_scale=product.scale,
        name=product.name,
    )
