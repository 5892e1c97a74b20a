"""Step 3 of the compiler: the synchronous product of the components, explored on the fly
(docs/compiler.md §4).

A product state is `(pos0, cluster states...)`: the formulas still demanded at position 0 (empty
after it) and, per cluster, the tuple of its components' state numbers. Components linked by "is an
argument of" form a *cluster*; the edges of a product state are the combinations of its clusters'
edges, each cluster's computed once per cluster state (memoized).
"""
from __future__ import annotations

from typing import Callable, Hashable, Iterable, NamedTuple

from ...errors import CompileBudgetExceeded
from ...graphs.explore import BreadthFirst
from ...logic.ast import FALSE, TRUE, Formula, Next, Release, Temporal, Until
from ..components import Component, NextComponent, ReleaseComponent, UntilComponent
from .bounds import Bounds, merge, merge_bounds, weaker
from .effort import Effort
from .normal import conjuncts, maximal_temporal, sizes
from .sizes import check_groups, raised_once
from .skeletons import EMPTY, TRUE_TERM, Skeletons, Term

__all__ = ["LocalEdge", "Raw", "Option", "Product", "explore", "subsume"]


class LocalEdge(NamedTuple):
    """An edge of a cluster or of the product, from a state left implicit."""

    pos: frozenset
    neg: frozenset
    bounds: Bounds
    resets: frozenset
    target: tuple


class Raw(NamedTuple):
    """An edge between numbered locations (the automata of `reduce`)."""

    src: int
    tgt: int
    pos: frozenset
    neg: frozenset
    bounds: Bounds
    resets: frozenset


class Option(NamedTuple):
    """A component's option prepared for the product: the DNF terms of its demands, the bounds of
    its constraints, its resets and the number of its target state."""

    terms: tuple[Term, ...]
    bounds: Bounds
    resets: frozenset
    target: int


def subsume(edges: Iterable[LocalEdge]) -> list[LocalEdge]:
    """Drop edges implied by another with the same target and resets (and duplicates)."""
    buckets: dict[tuple, list[LocalEdge]] = {}
    for e in edges:
        insert(buckets.setdefault((e.target, e.resets), []), e)
    return [e for group in buckets.values() for e in group]


def insert(antichain: list, item: tuple) -> None:
    """Add `item`, whose first three parts are a guard (pos, neg, bounds), to a list of items with
    pairwise incomparable guards: an item whose guard implies another's is left out."""
    p, n, b = item[0], item[1], item[2]
    for g in antichain:
        if g[0] <= p and g[1] <= n and weaker(g[2], b):
            return  # implied by a weaker guard already there (or equal)
    antichain[:] = [g for g in antichain if not (p <= g[0] and n <= g[1] and weaker(b, g[2]))]
    antichain.append(item)


def explore(start: tuple, successors: Callable[[tuple], Iterable[LocalEdge]],
            effort: Effort) -> tuple[list, list[Raw]]:
    """Breadth-first exploration from `start`: the states and the edges (source and target numbered).

    Raises `CompileBudgetExceeded` when more than `effort.max_locations` states are reached (and
    `effort`'s time or memory errors when those budgets are spent)."""
    budget = effort.max_locations
    edges: list[Raw] = []
    bfs = BreadthFirst([start], max_states=budget, exceeded=lambda n: CompileBudgetExceeded(
        f"the automaton for {effort.what} exceeds the budget of {budget} locations{effort.hint}",
        {"locations": n, "edges": len(edges)}, limit=budget))
    for i, s in bfs:
        effort.tick({"locations": len(bfs), "edges": len(edges)})
        for p, n, b, r, t in successors(s):
            edges.append(Raw(i, bfs.id(t), p, n, b, r))
    return bfs.states, edges


class Product:
    """The components of an NNF formula and their synchronous product (see the module docstring).

    `max_groups` caps the groups per component (tests only, see `compile_tba`); `effort` bounds
    the exploration.

    Raises `CompileBudgetExceeded` when a component's group count alone exceeds the location budget.
    """

    def __init__(self, nnf: Formula, max_groups: int | None, effort: Effort):
        self.nnf = nnf
        self.scale = nnf.denominator_lcm()
        self.effort = effort
        self.sk = Skeletons()
        temporal = [g for g in nnf.subformulas() if isinstance(g, Temporal)]
        size = sizes(nnf)
        self.texts: dict[Formula, str] = {}
        for g in temporal:  # printing every subformula is quadratic on deep chains: within the budget
            self.texts[g] = str(g)
            effort.tick()
        temporal.sort(key=lambda g: (-size[g], self.texts[g]))
        # clusters: temporal subformulas linked by "argument of" (union-find), parents first
        parent = {g: g for g in temporal}

        def find(g):
            while parent[g] != g:
                parent[g] = parent[parent[g]]
                g = parent[g]
            return g

        for g in temporal:
            for c in g.children():
                for h in maximal_temporal(c):
                    parent[find(h)] = find(g)
        once = raised_once(temporal)
        groups: dict[Formula, list[Temporal]] = {}
        for g in temporal:  # already sorted by decreasing size: parents before children
            groups.setdefault(find(g), []).append(g)
        # one component per temporal subformula; the X components of a cluster share its X clock
        self.components: dict[Formula, Component] = {}
        self.xclocks: dict[str, int] = {}
        counts = {"U": 0, "R": 0, "X": 0}
        for k, members in enumerate(groups.values()):
            for g in members:
                cap = 1 if g in once else max_groups  # one obligation ever: one group
                if isinstance(g, Next):
                    counts["X"] += 1
                    self.xclocks[f"x{k}"] = k
                    self.components[g] = NextComponent(g, f"X{counts['X']}", f"x{k}", self.scale)
                elif isinstance(g, Until):
                    counts["U"] += 1
                    self.components[g] = UntilComponent(g, f"U{counts['U']}", self.scale, cap)
                else:
                    assert isinstance(g, Release), "normalised formulas have only Next, Until and Release"
                    counts["R"] += 1
                    self.components[g] = ReleaseComponent(g, f"R{counts['R']}", self.scale, cap)
        check_groups(self.components.values(), effort.max_locations)
        self.clusters: list[tuple[Component, ...]] = [
            tuple(self.components[g] for g in members) for members in groups.values()]
        self.cluster_of = {c.node: k for k, cl in enumerate(self.clusters) for c in cl}
        self.buchi = [c for cl in self.clusters for c in cl if c.buchi]
        self._opt_memo: dict[tuple, list[Option]] = {}
        self._local_memo: dict[tuple, list[LocalEdge]] = {}
        self.comp_ids: dict[Formula, dict[Hashable, int]] = {g: {} for g in temporal}
        self.comp_states: dict[Formula, list[Hashable]] = {g: [] for g in temporal}

    def initial(self) -> tuple | None:
        """The initial state: temporal conjuncts pre-raised, the others demanded at position 0
        (None when a conjunct is `false`)."""
        parts = conjuncts(self.nnf)
        if FALSE in parts:
            return None
        pre = {c for c in parts if isinstance(c, Temporal)}
        pos0 = tuple(sorted({c for c in parts if not isinstance(c, Temporal) and c != TRUE}, key=str))
        states = []
        for cl in self.clusters:
            states.append(tuple(self.sid(c, c.pre_raised() if c.node in pre else c.initial()) for c in cl))
        return (pos0,) + tuple(states)

    def options(self, comp: Component, sid: int, raised: bool) -> list[Option]:
        """Options of `comp` in its state number `sid`, prepared (memoized)."""
        key = (comp.node, sid, raised)
        got = self._opt_memo.get(key)
        if got is None:
            got = []
            for opt in comp.options(self.comp_states[comp.node][sid], raised):
                bounds = merge((), opt.constraints)
                if bounds is None:
                    continue
                got.append(Option(self.sk.all(opt.demands), bounds, opt.resets, self.sid(comp, opt.target)))
            self._opt_memo[key] = got
        return got

    def sid(self, comp: Component, state: Hashable) -> int:
        """The number of `comp`'s state `state` (numbered in order of discovery)."""
        ids = self.comp_ids[comp.node]
        sid = ids.get(state)
        if sid is None:
            sid = ids[state] = len(ids)
            self.comp_states[comp.node].append(state)
        return sid

    def local_edges(self, k: int, cstate: tuple, ext: frozenset) -> list[LocalEdge]:
        """The edges of cluster `k` from its state `cstate`, given obligations `ext` raised from
        outside (position 0). Components are visited parents first; partial edges that agree on
        what is still to be raised, the resets and the targets so far keep only their weakest
        guards (an antichain), since the rest of the enumeration depends on nothing else."""
        key = (k, cstate, ext)
        got = self._local_memo.get(key)
        if got is not None:
            return got
        comps = self.clusters[k]
        later = [frozenset(c.node for c in comps[i:]) for i in range(len(comps) + 1)]
        # frontier: (raised among later components, resets, targets) -> [(pos, neg, bounds)]
        frontier: dict[tuple, list] = {(ext & later[0], EMPTY, ()): [(EMPTY, EMPTY, ())]}
        for i, comp in enumerate(comps):
            nxt: dict[tuple, list] = {}
            rest = later[i + 1]
            for (raised, resets, targets), guards in frontier.items():
                for terms, obounds, oresets, target in self.options(comp, cstate[i], comp.node in raised):
                    r2 = resets | oresets if oresets else resets
                    t2 = targets + (target,)
                    for pos, neg, bounds in guards:
                        b2 = merge_bounds(bounds, obounds)
                        if b2 is None:
                            continue
                        for tp, tn, tb in terms:
                            p2, n2 = pos | tp, neg | tn
                            if p2 & n2:
                                continue
                            insert(nxt.setdefault(((raised | tb) & rest, r2, t2), []), (p2, n2, b2))
            frontier = nxt
        out = [LocalEdge(p, n, b, r, t) for (_, r, t), guards in frontier.items() for p, n, b in guards]
        self._local_memo[key] = out
        return out

    def edges(self, state: tuple) -> list[LocalEdge]:
        """The edges of the product state `state` (combinations of its clusters' edges)."""
        pos0, cstates = state[0], state[1:]
        terms = self.sk.all(pos0) if pos0 else (TRUE_TERM,)
        out: list[LocalEdge] = []
        for tp, tn, tb in terms:
            ext: dict[int, set] = {}
            for b in tb:
                ext.setdefault(self.cluster_of[b], set()).add(b)
            partial: list[tuple] = [(tp, tn, (), EMPTY, ())]
            for k, cs in enumerate(cstates):
                local = self.local_edges(k, cs, frozenset(ext.get(k, ())))
                nxt = []
                for p, n, b, r, t in partial:
                    for lp, ln, lb, lr, lt in local:
                        p2, n2 = p | lp, n | ln
                        if p2 & n2:
                            continue
                        b2 = merge_bounds(b, lb)
                        if b2 is None:
                            continue
                        nxt.append((p2, n2, b2, r | lr, t + (lt,)))
                partial = nxt
                if not partial:
                    break
            out.extend(LocalEdge(p, n, b, r, ((),) + t) for p, n, b, r, t in partial)
        return subsume(out)

    def explore(self) -> tuple[list, list[Raw], int | None]:
        """The reachable product states, the edges between them, the initial state's number."""
        init = self.initial()
        if init is None:
            return [], [], None
        states, edges = explore(init, self.edges, self.effort)
        return states, edges, 0

    def independent(self) -> bool:
        """Whether nothing is demanded at position 0 beyond pre-raised obligations and the clusters
        read pairwise disjoint propositions (their clocks are disjoint by construction)."""
        init = self.initial()
        if init is None or init[0]:
            return False
        seen: set[str] = set()
        for cl in self.clusters:
            atoms = frozenset().union(*(c.node.atoms() for c in cl))
            if atoms & seen:
                return False
            seen |= atoms
        return True

    def cluster_states(self, k: int, start: tuple) -> tuple[list, list[Raw]]:
        """Cluster `k` alone, explored from its state `start` (for `reduce.compose`)."""
        return explore(start, lambda cs: self.local_edges(k, cs, EMPTY), self.effort)

    def cluster_acceptance(self, k: int, states: list[tuple]) -> list[set[int]]:
        """The acceptance sets of cluster `k` over its explored `states`."""
        out = []
        for idx, comp in enumerate(self.clusters[k]):
            if comp.buchi:
                cs = self.comp_states[comp.node]
                out.append({i for i, s in enumerate(states) if comp.accepting(cs[s[idx]])})
        return out

    def accepting_sets(self, states: list[tuple]) -> list[set[int]]:
        """One acceptance set per Büchi component, over the explored product `states`."""
        sets = []
        for comp in self.buchi:
            k = self.cluster_of[comp.node]
            idx = self.clusters[k].index(comp)
            cs = self.comp_states[comp.node]
            sets.append({i for i, s in enumerate(states) if comp.accepting(cs[s[1 + k][idx]])})
        return sets

    def describe(self, state: tuple) -> str:
        """What a product state has pending, in words (the locations' `meta`)."""
        parts = []
        if state[0]:
            parts.append("position 0: " + " && ".join(str(f) for f in state[0]))
        for k in range(len(self.clusters)):
            text = self.describe_cluster(k, state[1 + k])
            if text:
                parts.append(text)
        return "; ".join(parts) or "nothing pending"

    def describe_cluster(self, k: int, cstate: tuple) -> str:
        parts = []
        for comp, sid in zip(self.clusters[k], cstate):
            s = self.comp_states[comp.node][sid]
            if s != comp.initial():
                parts.append(f"{self.texts[comp.node]}: {comp.describe(s)}")
        return "; ".join(parts)

    def clock_roles(self) -> dict[str, str]:
        """What each clock of the components measures (the automaton's `meta`)."""
        roles = {}
        for comp in self.components.values():
            roles.update(comp.clock_roles())
        for x in self.xclocks:
            roles[x] = "time since the previous position (X obligations)"
        return roles
