"""The explicit Büchi WTS (`BuchiWTSGraph`: the one class for the reachable product and for the
explicit graphs the exporters read), its edges, JSON form, and the exploration that builds it
from an on-the-fly `BuchiWTS`."""
from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from typing import TYPE_CHECKING, Hashable, NamedTuple

from ...errors import InputError, SearchBudgetExceeded
from ...graphs import BreadthFirst, live_states
from ...logic.words import fraction_to_json
from ..wts import WTS, Transition
from .discrete import INF, ProductState

if TYPE_CHECKING:
    from ...budget import MemoryBudget
    from .buchi_wts import BuchiWTS

class GraphEdge(NamedTuple):
    """One edge of an explicit Büchi WTS: source and target states, exact unscaled weight, WTS
    action (a named tuple, so `for s, t, w, a in graph.edges` works too)."""

    source: Hashable
    target: Hashable
    weight: Fraction
    action: object = None


@dataclass(frozen=True)
class BuchiWTSGraph:
    """An explicit Büchi WTS (paper Def. def: buchi_WTS): the one class for the reachable product
    (`BuchiWTS.explore()`) and for every explicit graph the exporters read (immutable).

    Fields: `states` (unique hashable states; the product's are readable names such as
    "s0|q1,c=3/2", in breadth-first order from the initial states), `initial`, `edges`
    (`GraphEdge`s), `labels` ((state, L(s)) pairs; also `label(state)`), `acceptance` (one
    frozenset of states per acceptance set, generalized Büchi; the empty tuple means every
    infinite run accepts), `name`, `ap` (default: the union of the labels). Filled for the product
    only: `product_states` (the decoded `(s, ((q, ν), ...))` per state, same order), `automata`
    (automaton names), `clocks` (clock names per automaton), `time_scale` (clock values are
    unscaled; times this scale they are the integers the search used; ∞ is `INF`).

    Raises:
        InputError: an edge, initial state, label or acceptance set names an unknown state, a
            weight is not positive, or states repeat.

    Examples:
        >>> g = BuchiWTSGraph(("a", "b"), frozenset({"a"}), (GraphEdge("a", "b", Fraction(1)),
        ...                   GraphEdge("b", "b", Fraction(1, 2))), (("b", frozenset({"p"})),), (frozenset({"b"}),))
        >>> g.label("a"), g.label("b"), sorted(g.ap), g.weights()
        (frozenset(), frozenset({'p'}), ['p'], (Fraction(1, 1), Fraction(1, 2)))
    """

    states: tuple[Hashable, ...]
    initial: frozenset
    edges: tuple[GraphEdge, ...]
    labels: tuple[tuple[Hashable, frozenset[str]], ...]
    acceptance: tuple[frozenset, ...]
    name: str = "T⊗A"
    ap: frozenset[str] | None = None
    product_states: tuple[ProductState, ...] = ()
    automata: tuple[str, ...] = ()
    clocks: tuple[tuple[str, ...], ...] = ()
    time_scale: int = 1

    def __post_init__(self) -> None:
        put = object.__setattr__
        put(self, "states", tuple(self.states))
        put(self, "initial", frozenset(self.initial))
        put(self, "edges", tuple(e if isinstance(e, GraphEdge) else GraphEdge(*e) for e in self.edges))
        put(self, "labels", tuple((s, frozenset(lab)) for s, lab in self.labels))
        put(self, "acceptance", tuple(frozenset(a) for a in self.acceptance))
        if self.ap is None:
            put(self, "ap", frozenset().union(*(lab for _, lab in self.labels)))
        where = f"Büchi WTS {self.name}"
        known = set(self.states)
        if len(known) != len(self.states):
            raise InputError(where, "states repeat")
        if self.product_states and len(self.product_states) != len(self.states):
            raise InputError(where, "product_states must match states one to one")
        for k, e in enumerate(self.edges):
            if e.source not in known or e.target not in known:
                raise InputError(f"{where}: edges[{k}]", f"{e.source!r} -> {e.target!r} names an unknown state")
            if not e.weight > 0:
                raise InputError(f"{where}: edges[{k}].weight", f"weights must be positive, got {e.weight}")
        for what, group in (("initial", self.initial), ("labels", [s for s, _ in self.labels]),
                            *((f"acceptance[{j}]", a) for j, a in enumerate(self.acceptance))):
            bad = [s for s in group if s not in known]
            if bad:
                raise InputError(f"{where}: {what}", f"{bad[0]!r} is not a state")

    def label(self, state: Hashable) -> frozenset[str]:
        """L(state) (empty for a state without labels)."""
        cache = self.__dict__.get("_labels")
        if cache is None:
            cache = dict(self.labels)
            self.__dict__["_labels"] = cache
        return cache.get(state, frozenset())

    def weights(self) -> tuple[Fraction, ...]:
        return tuple(e.weight for e in self.edges)

    def to_json(self) -> dict:
        """A JSON-ready dict (weights as exact numbers/strings "p/q", ∞ clocks as "inf"); states
        are written with `str`, the product's with their WTS state and automaton configurations."""
        def val(v):
            return "inf" if v == INF else fraction_to_json(v)

        def state(k: int, n) -> dict:
            out: dict[str, object] = {"name": str(n)}
            if self.product_states:
                st = self.product_states[k]
                out["wts_state"] = str(st[0])
                out["automata"] = [{"location": q, "clocks": [val(v) for v in nu]} for q, nu in st[1]]
            out["label"] = sorted(self.label(n))
            return out

        return {
            "name": self.name,
            "time_scale": self.time_scale,
            "automata": list(self.automata),
            "clocks": [list(c) for c in self.clocks],
            "ap": sorted(self.ap or ()),
            "states": [state(k, n) for k, n in enumerate(self.states)],
            "initial": sorted(map(str, self.initial)),
            "edges": [{"source": str(e.source), "target": str(e.target), "weight": fraction_to_json(e.weight),
                       **({"action": str(e.action)} if e.action is not None else {})} for e in self.edges],
            "acceptance": [sorted(map(str, acc)) for acc in self.acceptance],
        }

    def to_wts(self) -> WTS:
        """The graph as a plain `WTS` over the state names, forgetting acceptance and keeping the
        states where an infinite run starts (a WTS has no dead ends; the product has them where
        an automaton blocks): the same infinite runs.

        Raises:
            InputError: no infinite run starts in an initial state.
        """
        index = {s: k for k, s in enumerate(self.states)}
        adj: list[list[int]] = [[] for _ in self.states]
        for e in self.edges:
            adj[index[e.source]].append(index[e.target])
        live = live_states(adj)
        keep = [s for s, ok in zip(self.states, live) if ok]
        initial = [s for s in self.initial if live[index[s]]]
        if not initial:
            raise InputError(f"Büchi WTS {self.name}", "no infinite run starts in an initial state")
        names = {s: str(s) for s in keep}
        return WTS(tuple(names.values()), frozenset(names[s] for s in initial), self.ap or frozenset(),
                   tuple((names[s], lab) for s, lab in self.labels if live[index[s]]),
                   tuple(Transition(names[e.source], names[e.target], e.weight,
                                    None if e.action is None else str(e.action))
                         for e in self.edges if live[index[e.source]] and live[index[e.target]]),
                   self.name)


def explore_graph(product: BuchiWTS, max_states: int | None = None,
                  memory: MemoryBudget | None = None) -> BuchiWTSGraph:
    """The reachable part of `product` as an explicit `BuchiWTSGraph` (breadth-first ids).

    Raises:
        SearchBudgetExceeded: more than `max_states` reachable product states.
        MemoryBudgetExceeded: the process grew past `memory` (checked every 4,096 states).
        InputError: two WTS states print the same (the graph names states by `str`).
    """
    edges: list[tuple[int, int, Fraction, object]] = []
    bfs = BreadthFirst(product.initial_codes(), max_states=max_states, exceeded=lambda n: SearchBudgetExceeded(
        f"exploring {product.name}: more than {max_states} reachable product states (raise --max-states)",
        {"states": n, "transitions": len(edges)}, limit=max_states))
    ids, order = bfs.ids, bfs.states
    for i, c in bfs:
        if memory is not None and not (i + 1) & 4095:
            memory.check(f"exploring {product.name}", {"states": len(order), "transitions": len(edges)})
        for c2 in dict.fromkeys(product.successor_codes(c)):
            j = bfs.id(c2)
            for action, w in product.steps(c, c2):
                edges.append((i, j, Fraction(w, product.scale), action))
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
