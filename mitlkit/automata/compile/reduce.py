"""Step 4 of the compiler: language-preserving reductions (docs/compiler.md §9).

`ReducibleAutomaton` is a mutable automaton over integer locations and `Raw` edges; `reduce()`
removes dead locations, evaluates position 0, drops dead resets, merges equal clocks, removes
implied edges and merges bisimilar locations, until nothing changes. `compose` builds the product
of reduced factors over disjoint propositions and clocks, which needs no further reduction.
"""
from __future__ import annotations

import itertools
from collections import deque
from typing import Hashable

from ...errors import CompileBudgetExceeded
from ...graphs import accepting_components, closure
from .bounds import Bounds, as_constraints, holds_at_zero, merge
from .effort import Effort
from .build import clock_order
from .product import LocalEdge, Raw, subsume
from .skeletons import EMPTY

__all__ = ["ReducibleAutomaton", "compose"]


class ReducibleAutomaton:
    """A mutable automaton over integer locations, for the reduction passes."""

    def __init__(self, n: int, edges: list[Raw], initial: set[int], acceptance: list[set[int]], names: dict[int, str]):
        self.locs = set(range(n))
        self.edges = edges
        self.initial = set(initial)
        self.acceptance = acceptance
        self.names = names

    def restrict(self, keep: set[int]) -> None:
        self.locs &= keep
        self.initial &= keep
        self.edges = [e for e in self.edges if e.src in keep and e.tgt in keep]
        self.acceptance = [a & keep for a in self.acceptance]

    def prune(self) -> None:
        """Keep locations reachable from the initial ones that can reach an accepting cycle."""
        succ: dict[int, set[int]] = {q: set() for q in self.locs}
        for e in self.edges:
            succ[e.src].add(e.tgt)
        self.restrict(closure(self.initial, succ.__getitem__))
        order = sorted(self.locs)
        index = {q: k for k, q in enumerate(order)}
        adj = [sorted(index[t] for t in succ[q] if t in index) for q in order]
        masks = [sum(1 << k for k, a in enumerate(self.acceptance) if q in a) for q in order]
        good = {order[v] for comp in accepting_components(adj, masks.__getitem__, (1 << len(self.acceptance)) - 1)
                for v in comp}
        pred: dict[int, set[int]] = {q: set() for q in self.locs}
        for e in self.edges:
            pred[e.tgt].add(e.src)
        self.restrict(closure(good, pred.__getitem__))

    def specialize_position_zero(self) -> None:
        """Edges leaving an initial location that no edge enters read position 0, where every clock
        is 0: evaluate their clock constraints and drop their resets."""
        entered = {e.tgt for e in self.edges}
        fresh = self.initial - entered
        if not fresh:
            return
        out = []
        for e in self.edges:
            if e.src in fresh:
                if not holds_at_zero(e.bounds):
                    continue
                e = e._replace(bounds=(), resets=EMPTY)
            out.append(e)
        self.edges = out

    def drop_dead_resets(self) -> None:
        """Remove resets of clocks that are not read before being reset again (or never).

        live(q) = clocks read on an edge leaving q, or live at an edge's target and not reset by it
        (least fixpoint, by a worklist over predecessors)."""
        live: dict[int, set[str]] = {q: set() for q in self.locs}
        into: dict[int, list[Raw]] = {q: [] for q in self.locs}
        for e in self.edges:
            live[e.src].update(c for c, _, _ in e.bounds)
            into[e.tgt].append(e)
        work = deque(self.locs)
        queued = set(self.locs)
        while work:
            t = work.popleft()
            queued.discard(t)
            lt = live[t]
            for e in into[t]:
                add = lt - e.resets if e.resets else lt
                src = live[e.src]
                if not add <= src:
                    src |= add
                    if e.src not in queued:
                        queued.add(e.src)
                        work.append(e.src)
        self.edges = [e if not e.resets or e.resets <= live[e.tgt] else e._replace(resets=e.resets & live[e.tgt])
                      for e in self.edges]

    def merge_equal_clocks(self) -> None:
        """Clocks reset on exactly the same edges are always equal (all are 0 at position 0)."""
        resets_of: dict[str, list[int]] = {c: [] for c in self.clocks()}
        for k, e in enumerate(self.edges):
            for c in e.resets:
                resets_of[c].append(k)
        rep: dict[str, str] = {}
        by_key: dict[tuple, str] = {}
        for c in sorted(resets_of, key=clock_order):
            rep[c] = by_key.setdefault(tuple(resets_of[c]), c)
        moved = {c for c in rep if rep[c] != c}
        if not moved:
            return
        out = []
        for e in self.edges:
            s, t, p, n, b, r = e
            if any(c in moved for c, _, _ in b) or r & moved:
                merged = merge((), ((rep[c], op, v) for c, op, v in as_constraints(b)))
                if merged is None:
                    continue
                e = Raw(s, t, p, n, merged, frozenset(rep[c] for c in r))
            out.append(e)
        self.edges = out

    def clocks(self) -> set[str]:
        cs: set[str] = set()
        for e in self.edges:
            cs |= {c for c, *_ in e.bounds}
            cs |= e.resets
        return cs

    def subsume(self) -> None:
        edges = [LocalEdge(p, n, b, r, (s, t)) for s, t, p, n, b, r in self.edges]
        self.edges = [Raw(st[0], st[1], p, n, b, r) for p, n, b, r, st in subsume(edges)]

    def minimize(self) -> None:
        """Merge bisimilar locations (same letter guards, clock guards, resets, target classes)."""
        block: dict[int, Hashable] = {q: tuple(q in a for a in self.acceptance) for q in self.locs}
        out_edges: dict[int, list[Raw]] = {q: [] for q in self.locs}
        for e in self.edges:
            out_edges[e.src].append(e)
        n_blocks = len(set(block.values()))
        while True:
            sig = {q: (block[q], frozenset((p, n, b, r, block[t]) for _, t, p, n, b, r in out_edges[q]))
                   for q in self.locs}
            ids: dict[tuple, int] = {}
            new: dict[int, Hashable] = {q: ids.setdefault(sig[q], len(ids)) for q in sorted(self.locs)}
            if len(ids) == n_blocks:
                break
            n_blocks = len(ids)
            block = new
        block = new
        rep: dict[Hashable, int] = {}
        for q in sorted(self.locs):
            rep.setdefault(block[q], q)
        if len(rep) == len(self.locs):
            return
        m = {q: rep[block[q]] for q in self.locs}
        self.locs = set(rep.values())
        self.initial = {m[q] for q in self.initial}
        self.edges = list({Raw(m[s], m[t], p, n, b, r) for s, t, p, n, b, r in self.edges})
        self.acceptance = [{m[q] for q in a} for a in self.acceptance]

    def signature(self) -> tuple[int, int, int, int]:
        return (len(self.locs), len(self.edges), len(self.clocks()), sum(len(e.resets) for e in self.edges))

    def reduce(self, effort: Effort | None = None) -> None:
        """Apply the reductions until nothing changes (checking `effort`'s budgets between passes)."""
        self.prune()
        self.specialize_position_zero()
        before = None
        while before != self.signature():
            before = self.signature()
            if effort is not None:
                effort.check({"locations": before[0], "edges": before[1]})
            self.drop_dead_resets()
            self.merge_equal_clocks()
            self.subsume()
            self.minimize()
            self.prune()
            self.specialize_position_zero()


def compose(autos: list[ReducibleAutomaton], effort: Effort) -> ReducibleAutomaton:
    """The synchronous product of automata over disjoint propositions and clocks.

    Each factor is reduced (pruned, minimal, subsumption-free), and so is the product: an edge of
    the product implies another only if each factor's edge implies the other factor's; a product
    location is live when each factor's is (zip infinite accepting paths); bisimilar product
    locations have bisimilar factors."""
    factors = []
    for a in autos:
        succ: dict[int, list[Raw]] = {}
        for e in a.edges:
            succ.setdefault(e.src, []).append(e)
        factors.append(succ)
    inits = list(itertools.product(*(sorted(a.initial) for a in autos)))
    ids = {t: n for n, t in enumerate(inits)}
    states = list(inits)
    edges: list[Raw] = []
    queue = deque(range(len(states)))
    while queue:
        i = queue.popleft()
        effort.tick({"locations": len(states), "edges": len(edges)})
        combos: list[tuple[frozenset, frozenset, Bounds, frozenset, tuple[int, ...]]] = [(EMPTY, EMPTY, (), EMPTY, ())]
        for q, succ in zip(states[i], factors):
            combos = [(p | e.pos, n | e.neg, b + e.bounds, r | e.resets, t + (e.tgt,))
                      for p, n, b, r, t in combos for e in succ.get(q, ())]
        for p, n, b, r, t in combos:
            j = ids.get(t)
            if j is None:
                if len(states) >= effort.max_locations:
                    raise CompileBudgetExceeded(
                        f"the automaton for {effort.what} exceeds the budget of {effort.max_locations} "
                        f"locations{effort.hint}", {"locations": len(states), "edges": len(edges)},
                        limit=effort.max_locations)
                j = ids[t] = len(states)
                states.append(t)
                queue.append(j)
            edges.append(Raw(i, j, p, n, tuple(sorted(b)), r))
    acceptance = [{i for i, t in enumerate(states) if t[k] in acc} for k, a in enumerate(autos) for acc in a.acceptance]
    names = {i: "; ".join(x for x in (a.names.get(q, "") for a, q in zip(autos, t)) if x) or "nothing pending"
             for i, t in enumerate(states)}
    return ReducibleAutomaton(len(states), edges, set(range(len(inits))), acceptance, names)
