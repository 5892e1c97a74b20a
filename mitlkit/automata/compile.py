"""MITL → timed Büchi automaton: the compositional construction of docs/compiler.md.

`compile_tba(formula)` accepts exactly the timed words (infinite, strictly increasing, diverging
timestamps; point-wise non-strict semantics of `mitlkit.logic.semantics`) that satisfy `formula` at
position 0, for every future MITL formula of the grammar.

Outline:

1. The formula is simplified and put in negation normal form over `p, !p, &&, ||, X_I, U_I, R_I`.
2. Each distinct temporal subformula ψ gets a component (`mitlkit.automata.components`) that checks
   every obligation "ψ holds here" raised at a position. An argument φ of ψ is demanded through its
   *skeleton*: a positive Boolean combination of literals and of obligations of its maximal temporal
   subformulas, expanded into a DNF; the product picks one term per demand.
3. The TBA is the synchronous product of the components, explored on the fly from the initial
   state. Temporal conjuncts of the formula are "pre-raised" (one group opened at time 0, no reset);
   the other conjuncts are demanded at position 0. Components that never share a subformula form
   independent *clusters*: the edges of a product state are the combinations of each cluster's
   edges, computed (and memoized) per cluster. A conjunction of temporal formulas over disjoint
   propositions is compiled cluster by cluster, each reduced, and the factors composed.
4. The result is reduced without changing its language: dead locations (no accepting cycle
   reachable in the untimed graph) are removed, resets of clocks never read before their next reset
   are dropped, clocks that are always equal are merged, edges implied by another edge with the same
   source, target and resets are dropped, and bisimilar locations are merged.
"""
from __future__ import annotations

import functools
import itertools
import math
import re
from collections import deque
from fractions import Fraction
from typing import Hashable, Iterable, Sequence

from ..errors import CompileBudgetExceeded, MitlkitError
from ..logic.ast import (
    FALSE, TRUE, And, Atom, Const, Formula, Next, Not, Or, Release, Temporal, Until,
)
from ..logic.normal import simplify, simplify_boolean, to_nnf
from .acceptance import strongly_connected_components
from .components import Component, NextComponent, ReleaseComponent, UntilComponent
from .tba import ClockConstraint, Edge, TimedBuchiAutomaton

__all__ = ["compile_tba", "prepare"]

ZERO = Fraction(0)

#: default bound on product locations explored before giving up with `CompileBudgetExceeded`
MAX_LOCATIONS = 200_000


# -- 1. normal form ------------------------------------------------------------------------------------

def prepare(formula: Formula) -> Formula:
    """`formula` simplified and in negation normal form (same truth value at every position)."""
    return _fold(to_nnf(simplify(formula)))


def _fold(f: Formula) -> Formula:
    """Exact constant folding on an NNF formula, bottom-up."""
    memo: dict[Formula, Formula] = {}
    for g in f.subformulas():
        memo[g] = _fold_node(g, memo)
    return memo[f]


@functools.lru_cache(maxsize=4096)
def _negated(f: Formula) -> Formula:
    """The folded NNF of `!f` (for recognizing φ && !φ and φ || !φ)."""
    return _fold(to_nnf(f, True))


def _fold_node(g: Formula, memo: dict[Formula, Formula]) -> Formula:
    if isinstance(g, (Const, Atom, Not)):
        return g
    if isinstance(g, (And, Or)):
        a, b = memo[g.left], memo[g.right]
        out = simplify_boolean(type(g), a, b)
        if isinstance(out, (And, Or)) and b == _negated(a):  # φ && !φ = false, φ || !φ = true
            return FALSE if isinstance(g, And) else TRUE
        return out
    if isinstance(g, Next):
        a = memo[g.arg]
        return FALSE if a == FALSE else Next(a, g.interval)
    if isinstance(g, Until):
        a, b = memo[g.left], memo[g.right]
        if b == FALSE:
            return FALSE
        if a == TRUE and b == TRUE and (g.interval.contains(0) or g.interval.hi is None):
            return TRUE  # some position lies at a distance in I: this one, or one far enough
        if a == FALSE:  # the witness must be the position itself
            return b if g.interval.contains(0) else FALSE
        return Until(a, b, g.interval)
    if isinstance(g, Release):
        a, b = memo[g.left], memo[g.right]
        if b == TRUE:
            return TRUE
        if a == FALSE and b == FALSE and (g.interval.contains(0) or g.interval.hi is None):
            return FALSE  # the dual of `true U_I true`
        if a == TRUE:  # released at once: only the position itself can be constrained
            return b if g.interval.contains(0) else TRUE
        return Release(a, b, g.interval)
    raise TypeError(f"not in negation normal form: {type(g).__name__}")  # pragma: no cover


# -- 2. skeletons as DNF -------------------------------------------------------------------------------

Term = tuple[frozenset, frozenset, frozenset]  # (positive atoms, negative atoms, raised temporal nodes)
EMPTY: frozenset = frozenset()


def _minimal(terms: Iterable[Term]) -> tuple[Term, ...]:
    """Drop duplicate terms and terms that demand a superset of another term's demands."""
    uniq = sorted(set(terms), key=lambda t: (len(t[0]) + len(t[1]) + len(t[2]), repr(t)))
    out: list[Term] = []
    for t in uniq:
        if not any(o[0] <= t[0] and o[1] <= t[1] and o[2] <= t[2] for o in out):
            out.append(t)
    return tuple(out)


def _conj(a: Sequence[Term], b: Sequence[Term]) -> tuple[Term, ...]:
    out = []
    for x in a:
        for y in b:
            pos, neg = x[0] | y[0], x[1] | y[1]
            if pos & neg:
                continue
            out.append((pos, neg, x[2] | y[2]))
    return _minimal(out)


class _Skeletons:
    """DNF of the skeleton of NNF formulas: which literals hold and which obligations are raised."""

    def __init__(self):
        self.memo: dict[Formula, tuple[Term, ...]] = {}
        self.multi: dict[tuple[Formula, ...], tuple[Term, ...]] = {(): ((EMPTY, EMPTY, EMPTY),)}

    def of(self, f: Formula) -> tuple[Term, ...]:
        got = self.memo.get(f)
        if got is not None:
            return got
        if isinstance(f, Const):
            got = ((EMPTY, EMPTY, EMPTY),) if f.value else ()
        elif isinstance(f, Atom):
            got = ((frozenset({f.name}), EMPTY, EMPTY),)
        elif isinstance(f, Not):
            assert isinstance(f.arg, Atom), "NNF negates atoms only"
            got = ((EMPTY, frozenset({f.arg.name}), EMPTY),)
        elif isinstance(f, Temporal):
            got = ((EMPTY, EMPTY, frozenset({f})),)
        elif isinstance(f, And):
            got = _conj(self.of(f.left), self.of(f.right))
        elif isinstance(f, Or):
            got = _minimal(self.of(f.left) + self.of(f.right))
        else:  # pragma: no cover
            raise TypeError(f"not in negation normal form: {type(f).__name__}")
        self.memo[f] = got
        return got

    def all(self, fs: tuple[Formula, ...]) -> tuple[Term, ...]:
        """DNF of the conjunction of `fs`."""
        got = self.multi.get(fs)
        if got is None:
            got = ((EMPTY, EMPTY, EMPTY),)
            for f in fs:
                got = _conj(got, self.of(f))
            self.multi[fs] = got
        return got


def _maximal_temporal(f: Formula) -> set[Formula]:
    """The temporal subformulas of `f` not below another temporal operator (the skeleton's bits)."""
    if isinstance(f, Temporal):
        return {f}
    out: set[Formula] = set()
    for c in f.children():
        out |= _maximal_temporal(c)
    return out


def _size(f: Formula) -> int:
    return 1 + sum(_size(c) for c in f.children())


# -- clock bounds (one interval per clock) -----------------------------------------------------------
#
# Constants are integers (the formula's constants times the LCM of their denominators). A clock's
# bounds are two integers: lo2 = 2b for `>= b`, 2b+1 for `> b`; hi2 = 2b for `<= b`, 2b−1 for `< b`.
# The interval is empty iff lo2 > hi2, a tighter bound is a larger lo2 or a smaller hi2.

INF = math.inf  # no upper bound; unlike a large integer it cannot collide with a real one
Bounds = tuple[tuple[str, int, int], ...]  # sorted (clock, lo2, hi2), trivial bounds left out


def _code(op: str, b: int) -> tuple[int, int]:
    return {">=": (2 * b, INF), ">": (2 * b + 1, INF), "<=": (0, 2 * b), "<": (0, 2 * b - 1),
            "==": (2 * b, 2 * b)}[op]


def _merge(bounds: Bounds, constraints: Iterable[tuple[str, str, int]]) -> Bounds | None:
    """`bounds` tightened by `constraints`; None if some clock's interval becomes empty."""
    d = {c: (lo, hi) for c, lo, hi in bounds}
    for clock, op, b in constraints:
        lo, hi = d.get(clock, (0, INF))
        clo, chi = _code(op, b)
        lo, hi = max(lo, clo), min(hi, chi)
        if lo > hi:
            return None
        d[clock] = (lo, hi)
    return tuple(sorted((c, lo, hi) for c, (lo, hi) in d.items() if (lo, hi) != (0, INF)))


def _merge_bounds(a: Bounds, b: Bounds) -> Bounds | None:
    """The conjunction of two bounds (sorted by clock); None if it is empty."""
    if not a:
        return b
    if not b:
        return a
    out = []
    i = j = 0
    na, nb = len(a), len(b)
    while i < na and j < nb:
        x, y = a[i], b[j]
        if x[0] == y[0]:
            lo, hi = max(x[1], y[1]), min(x[2], y[2])
            if lo > hi:
                return None
            out.append((x[0], lo, hi))
            i += 1
            j += 1
        elif x[0] < y[0]:
            out.append(x)
            i += 1
        else:
            out.append(y)
            j += 1
    out.extend(a[i:])
    out.extend(b[j:])
    return tuple(out)


def _as_constraints(bounds: Bounds):
    """(clock, op, bound) triples equivalent to `bounds`."""
    for c, lo, hi in bounds:
        if lo == hi and lo % 2 == 0:
            yield (c, "==", lo // 2)
            continue
        if lo > 0:
            yield (c, ">" if lo % 2 else ">=", lo // 2)
        if hi < INF:
            yield (c, "<" if hi % 2 else "<=", (hi + 1) // 2)


def _weaker(a: Bounds, b: Bounds) -> bool:
    """Whether every valuation satisfying `b` satisfies `a`."""
    if not a:
        return True
    db = {c: (lo, hi) for c, lo, hi in b}
    for c, lo, hi in a:
        blo, bhi = db.get(c, (0, INF))
        if blo < lo or bhi > hi:
            return False
    return True


def _holds_at_zero(bounds: Bounds) -> bool:
    return all(lo == 0 for _, lo, _ in bounds)


def _closure(start: Iterable[int], succ: dict[int, set[int]]) -> set[int]:
    """The locations reachable from `start` along `succ` (start included)."""
    seen = set(start)
    stack = list(seen)
    while stack:
        for t in succ[stack.pop()]:
            if t not in seen:
                seen.add(t)
                stack.append(t)
    return seen


# -- 3. the product --------------------------------------------------------------------------------

LocalEdge = tuple[frozenset, frozenset, Bounds, frozenset, tuple]  # pos, neg, bounds, resets, target
Raw = tuple[int, int, frozenset, frozenset, Bounds, frozenset]  # src, tgt, pos, neg, bounds, resets


def _subsume(edges: Iterable[LocalEdge], target_index: int = 4) -> list[LocalEdge]:
    """Drop edges implied by another with the same target and resets (and duplicates)."""
    buckets: dict[tuple, list[LocalEdge]] = {}
    for e in edges:
        _insert(buckets.setdefault((e[target_index], e[3]), []), e)
    return [e for group in buckets.values() for e in group]


def _insert(antichain: list, item: tuple) -> None:
    """Add `item`, whose first three parts are a guard (pos, neg, bounds), to a list of items with
    pairwise incomparable guards: an item whose guard implies another's is left out."""
    p, n, b = item[0], item[1], item[2]
    for g in antichain:
        if g[0] <= p and g[1] <= n and _weaker(g[2], b):
            return  # implied by a weaker guard already there (or equal)
    antichain[:] = [g for g in antichain if not (p <= g[0] and n <= g[1] and _weaker(b, g[2]))]
    antichain.append(item)


def _explore(start: tuple, successors, budget: int, what: Formula) -> tuple[list[tuple], list[Raw]]:
    """Breadth-first exploration from `start`: the states and the edges (source and target numbered)."""
    ids: dict[tuple, int] = {start: 0}
    states = [start]
    edges: list[Raw] = []
    queue = deque([0])
    while queue:
        i = queue.popleft()
        for p, n, b, r, t in successors(states[i]):
            j = ids.get(t)
            if j is None:
                if len(states) >= budget:
                    raise CompileBudgetExceeded(f"the automaton for {what} exceeds {budget} locations")
                j = ids[t] = len(states)
                states.append(t)
                queue.append(j)
            edges.append((i, j, p, n, b, r))
    return states, edges


class _Product:
    def __init__(self, nnf: Formula, max_groups: int | None, max_locations: int):
        self.nnf = nnf
        self.scale = nnf.denominator_lcm()
        self.max_locations = max_locations
        self.sk = _Skeletons()
        temporal = [g for g in nnf.subformulas() if isinstance(g, Temporal)]
        temporal.sort(key=lambda g: (-_size(g), str(g)))
        # clusters: temporal subformulas linked by "argument of" (union-find), parents first
        parent = {g: g for g in temporal}

        def find(g):
            while parent[g] != g:
                parent[g] = parent[parent[g]]
                g = parent[g]
            return g

        for g in temporal:
            for c in g.children():
                for h in _maximal_temporal(c):
                    parent[find(h)] = find(g)
        groups: dict[Formula, list[Formula]] = {}
        for g in temporal:  # already sorted by decreasing size: parents before children
            groups.setdefault(find(g), []).append(g)
        # one component per temporal subformula; the X components of a cluster share its X clock
        self.components: dict[Formula, Component] = {}
        self.xclocks: dict[str, int] = {}
        counts = {"U": 0, "R": 0, "X": 0}
        for k, members in enumerate(groups.values()):
            for g in members:
                if isinstance(g, Next):
                    counts["X"] += 1
                    self.xclocks[f"x{k}"] = k
                    self.components[g] = NextComponent(g, f"X{counts['X']}", f"x{k}", self.scale)
                elif isinstance(g, Until):
                    counts["U"] += 1
                    self.components[g] = UntilComponent(g, f"U{counts['U']}", self.scale, max_groups)
                else:
                    counts["R"] += 1
                    self.components[g] = ReleaseComponent(g, f"R{counts['R']}", self.scale, max_groups)
        self.clusters: list[tuple[Component, ...]] = [
            tuple(self.components[g] for g in members) for members in groups.values()]
        self.cluster_of = {c.node: k for k, cl in enumerate(self.clusters) for c in cl}
        self.buchi = [c for cl in self.clusters for c in cl if c.buchi]
        self._opt_memo: dict[tuple, list[tuple]] = {}
        self._local_memo: dict[tuple, list[LocalEdge]] = {}
        self.comp_ids: dict[Formula, dict[Hashable, int]] = {g: {} for g in temporal}
        self.comp_states: dict[Formula, list[Hashable]] = {g: [] for g in temporal}

    # initial state: temporal conjuncts pre-raised, the rest demanded at position 0
    def initial(self) -> tuple | None:
        conjuncts = _flatten_and(self.nnf)
        if FALSE in conjuncts:
            return None
        pre = {c for c in conjuncts if isinstance(c, Temporal)}
        pos0 = tuple(sorted({c for c in conjuncts if not isinstance(c, Temporal) and c != TRUE}, key=str))
        states = []
        for cl in self.clusters:
            states.append(tuple(self._sid(c, c.pre_raised() if c.node in pre else c.initial()) for c in cl))
        return (pos0,) + tuple(states)

    def _options(self, comp: Component, sid: int, raised: bool) -> list[tuple]:
        """Options of `comp` in its state number `sid`, prepared: (DNF terms of the demands,
        bounds of the constraints, resets, target state number)."""
        key = (comp.node, sid, raised)
        got = self._opt_memo.get(key)
        if got is None:
            got = []
            for opt in comp.options(self.comp_states[comp.node][sid], raised):
                bounds = _merge((), opt.constraints)
                if bounds is None:
                    continue
                got.append((self.sk.all(opt.demands), bounds, opt.resets, self._sid(comp, opt.target)))
            self._opt_memo[key] = got
        return got

    def _sid(self, comp: Component, state: Hashable) -> int:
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
                for terms, obounds, oresets, target in self._options(comp, cstate[i], comp.node in raised):
                    r2 = resets | oresets if oresets else resets
                    t2 = targets + (target,)
                    for pos, neg, bounds in guards:
                        b2 = _merge_bounds(bounds, obounds)
                        if b2 is None:
                            continue
                        for tp, tn, tb in terms:
                            p2, n2 = pos | tp, neg | tn
                            if p2 & n2:
                                continue
                            _insert(nxt.setdefault(((raised | tb) & rest, r2, t2), []), (p2, n2, b2))
            frontier = nxt
        out = [(p, n, b, r, t) for (_, r, t), guards in frontier.items() for p, n, b in guards]
        self._local_memo[key] = out
        return out

    def edges(self, state: tuple) -> list[LocalEdge]:
        pos0, cstates = state[0], state[1:]
        terms = self.sk.all(pos0) if pos0 else ((EMPTY, EMPTY, EMPTY),)
        out: list[LocalEdge] = []
        for tp, tn, tb in terms:
            ext: dict[int, set] = {}
            for b in tb:
                ext.setdefault(self.cluster_of[b], set()).add(b)
            partial: list[LocalEdge] = [(tp, tn, (), EMPTY, ())]
            for k, cs in enumerate(cstates):
                local = self.local_edges(k, cs, frozenset(ext.get(k, ())))
                nxt = []
                for p, n, b, r, t in partial:
                    for lp, ln, lb, lr, lt in local:
                        p2, n2 = p | lp, n | ln
                        if p2 & n2:
                            continue
                        b2 = _merge_bounds(b, lb)
                        if b2 is None:
                            continue
                        nxt.append((p2, n2, b2, r | lr, t + (lt,)))
                partial = nxt
                if not partial:
                    break
            out.extend((p, n, b, r, ((),) + t) for p, n, b, r, t in partial)
        return _subsume(out)

    def explore(self):
        init = self.initial()
        if init is None:
            return [], [], None
        states, edges = _explore(init, self.edges, self.max_locations, self.nnf)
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

    def cluster_automaton(self, k: int, start: tuple) -> "_Automaton":
        """Cluster `k` alone, explored from its state `start` (for `compose`)."""
        states, edges = _explore(start, lambda cs: self.local_edges(k, cs, EMPTY), self.max_locations, self.nnf)
        cl = self.clusters[k]
        acceptance = []
        for idx, comp in enumerate(cl):
            if comp.buchi:
                cs = self.comp_states[comp.node]
                acceptance.append({i for i, s in enumerate(states) if comp.accepting(cs[s[idx]])})
        names = {i: self._describe_cluster(k, s) for i, s in enumerate(states)}
        return _Automaton(len(states), edges, {0}, acceptance, names)

    def accepting_sets(self, states: list[tuple]) -> list[set[int]]:
        sets = []
        for comp in self.buchi:
            k = self.cluster_of[comp.node]
            idx = self.clusters[k].index(comp)
            cs = self.comp_states[comp.node]
            sets.append({i for i, s in enumerate(states) if comp.accepting(cs[s[1 + k][idx]])})
        return sets

    def describe(self, state: tuple) -> str:
        parts = []
        if state[0]:
            parts.append("position 0: " + " && ".join(str(f) for f in state[0]))
        for k in range(len(self.clusters)):
            text = self._describe_cluster(k, state[1 + k])
            if text:
                parts.append(text)
        return "; ".join(parts) or "nothing pending"

    def _describe_cluster(self, k: int, cstate: tuple) -> str:
        parts = []
        for comp, sid in zip(self.clusters[k], cstate):
            s = self.comp_states[comp.node][sid]
            if s != comp.initial():
                parts.append(f"{comp.node}: {comp.describe(s)}")
        return "; ".join(parts)


def _flatten_and(f: Formula) -> list[Formula]:
    if isinstance(f, And):
        return _flatten_and(f.left) + _flatten_and(f.right)
    return [f]


# -- 4. reductions -----------------------------------------------------------------------------------



class _Automaton:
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
        self.edges = [e for e in self.edges if e[0] in keep and e[1] in keep]
        self.acceptance = [a & keep for a in self.acceptance]

    def prune(self) -> None:
        """Keep locations reachable from the initial ones that can reach an accepting cycle."""
        succ: dict[int, set[int]] = {q: set() for q in self.locs}
        for e in self.edges:
            succ[e[0]].add(e[1])
        self.restrict(_closure(self.initial, succ))
        order = sorted(self.locs)
        index = {q: k for k, q in enumerate(order)}
        adj = [sorted(index[t] for t in succ[q] if t in index) for q in order]
        good: set[int] = set()
        for comp in strongly_connected_components(adj):
            members = {order[v] for v in comp}
            if len(comp) == 1 and comp[0] not in adj[comp[0]]:
                continue
            if all(members & a for a in self.acceptance):
                good |= members
        pred: dict[int, set[int]] = {q: set() for q in self.locs}
        for e in self.edges:
            pred[e[1]].add(e[0])
        self.restrict(_closure(good, pred))

    def specialize_position_zero(self) -> None:
        """Edges leaving an initial location that no edge enters read position 0, where every clock
        is 0: evaluate their clock constraints and drop their resets."""
        entered = {e[1] for e in self.edges}
        fresh = self.initial - entered
        if not fresh:
            return
        out = []
        for e in self.edges:
            if e[0] in fresh:
                if not _holds_at_zero(e[4]):
                    continue
                e = (e[0], e[1], e[2], e[3], (), EMPTY)
            out.append(e)
        self.edges = out

    def drop_dead_resets(self) -> None:
        """Remove resets of clocks that are not read before being reset again (or never).

        live(q) = clocks read on an edge leaving q, or live at an edge's target and not reset by it
        (least fixpoint, by a worklist over predecessors)."""
        live: dict[int, set[str]] = {q: set() for q in self.locs}
        into: dict[int, list[Raw]] = {q: [] for q in self.locs}
        for e in self.edges:
            live[e[0]].update(c for c, _, _ in e[4])
            into[e[1]].append(e)
        work = deque(self.locs)
        queued = set(self.locs)
        while work:
            t = work.popleft()
            queued.discard(t)
            lt = live[t]
            for e in into[t]:
                add = lt - e[5] if e[5] else lt
                src = live[e[0]]
                if not add <= src:
                    src |= add
                    if e[0] not in queued:
                        queued.add(e[0])
                        work.append(e[0])
        self.edges = [e if not e[5] or e[5] <= live[e[1]] else (e[0], e[1], e[2], e[3], e[4], frozenset(e[5] & live[e[1]]))
                      for e in self.edges]

    def merge_equal_clocks(self) -> None:
        """Clocks reset on exactly the same edges are always equal (all are 0 at position 0)."""
        resets_of: dict[str, list[int]] = {c: [] for c in self.clocks()}
        for k, e in enumerate(self.edges):
            for c in e[5]:
                resets_of[c].append(k)
        rep: dict[str, str] = {}
        by_key: dict[tuple, str] = {}
        for c in sorted(resets_of, key=_clock_order):
            rep[c] = by_key.setdefault(tuple(resets_of[c]), c)
        moved = {c for c in rep if rep[c] != c}
        if not moved:
            return
        out = []
        for e in self.edges:
            s, t, p, n, b, r = e
            if any(c in moved for c, _, _ in b) or r & moved:
                b = _merge((), ((rep[c], op, v) for c, op, v in _as_constraints(b)))
                if b is None:
                    continue
                e = (s, t, p, n, b, frozenset(rep[c] for c in r))
            out.append(e)
        self.edges = out

    def clocks(self) -> set[str]:
        cs: set[str] = set()
        for e in self.edges:
            cs |= {c for c, *_ in e[4]}
            cs |= e[5]
        return cs

    def subsume(self) -> None:
        edges = [(p, n, b, r, (s, t)) for s, t, p, n, b, r in self.edges]
        self.edges = [(st[0], st[1], p, n, b, r) for p, n, b, r, st in _subsume(edges)]

    def minimize(self) -> None:
        """Merge bisimilar locations (same letter guards, clock guards, resets, target classes)."""
        block = {q: tuple(q in a for a in self.acceptance) for q in self.locs}
        out_edges: dict[int, list[Raw]] = {q: [] for q in self.locs}
        for e in self.edges:
            out_edges[e[0]].append(e)
        n_blocks = len(set(block.values()))
        while True:
            sig = {q: (block[q], frozenset((p, n, b, r, block[t]) for _, t, p, n, b, r in out_edges[q]))
                   for q in self.locs}
            ids: dict[tuple, int] = {}
            new = {q: ids.setdefault(sig[q], len(ids)) for q in sorted(self.locs)}
            if len(ids) == n_blocks:
                break
            n_blocks = len(ids)
            block = new
        block = new
        rep: dict[int, int] = {}
        for q in sorted(self.locs):
            rep.setdefault(block[q], q)
        if len(rep) == len(self.locs):
            return
        m = {q: rep[block[q]] for q in self.locs}
        self.locs = set(rep.values())
        self.initial = {m[q] for q in self.initial}
        self.edges = list({(m[s], m[t], p, n, b, r) for s, t, p, n, b, r in self.edges})
        self.acceptance = [{m[q] for q in a} for a in self.acceptance]

    def signature(self) -> tuple[int, int, int, int]:
        return (len(self.locs), len(self.edges), len(self.clocks()), sum(len(e[5]) for e in self.edges))

    def reduce(self) -> None:
        self.prune()
        self.specialize_position_zero()
        before = None
        while before != self.signature():
            before = self.signature()
            self.drop_dead_resets()
            self.merge_equal_clocks()
            self.subsume()
            self.minimize()
            self.prune()
            self.specialize_position_zero()


def _compose(autos: list[_Automaton]) -> _Automaton:
    """The synchronous product of automata over disjoint propositions and clocks.

    Each factor is reduced (pruned, minimal, subsumption-free), and so is the product: an edge of
    the product implies another only if each factor's edge implies the other factor's; a product
    location is live when each factor's is (zip infinite accepting paths); bisimilar product
    locations have bisimilar factors."""
    factors = []
    for a in autos:
        succ: dict[int, list[Raw]] = {}
        for e in a.edges:
            succ.setdefault(e[0], []).append(e)
        factors.append(succ)
    inits = list(itertools.product(*(sorted(a.initial) for a in autos)))
    ids = {t: n for n, t in enumerate(inits)}
    states = list(inits)
    edges: list[Raw] = []
    queue = deque(range(len(states)))
    while queue:
        i = queue.popleft()
        combos = [(EMPTY, EMPTY, (), EMPTY, ())]
        for q, succ in zip(states[i], factors):
            combos = [(p | e[2], n | e[3], b + e[4], r | e[5], t + (e[1],))
                      for p, n, b, r, t in combos for e in succ.get(q, ())]
        for p, n, b, r, t in combos:
            j = ids.get(t)
            if j is None:
                j = ids[t] = len(states)
                states.append(t)
                queue.append(j)
            edges.append((i, j, p, n, tuple(sorted(b)), r))
    acceptance = [{i for i, t in enumerate(states) if t[k] in acc} for k, a in enumerate(autos) for acc in a.acceptance]
    names = {i: "; ".join(x for x in (a.names.get(q, "") for a, q in zip(autos, t)) if x) or "nothing pending"
             for i, t in enumerate(states)}
    return _Automaton(len(states), edges, set(range(len(inits))), acceptance, names)


# -- the public entry point -------------------------------------------------------------------------

def compile_tba(formula: Formula | str, *, name: str = "A", reduce: bool = True,
                max_locations: int = MAX_LOCATIONS, _max_groups: int | None = None) -> TimedBuchiAutomaton:
    """The timed Büchi automaton accepting exactly the timed words that satisfy `formula`.

    `formula` is a `Formula` or formula text. The automaton is edge-labelled (see
    `mitlkit.automata.tba`); `tba.to_location_labelled()` gives the paper's location-labelled form.
    `reduce=False` skips the language-preserving reductions (for inspection and tests).
    Raises `CompileBudgetExceeded` (a `MitlkitError`) when the product exceeds `max_locations`.
    `_max_groups` caps the number of groups per component below the proven bound: the automaton is
    then incomplete in general; it exists only so that tests can show the bounds are needed.
    """
    if isinstance(formula, str):
        from ..logic.parser import parse

        formula = parse(formula)
    if not isinstance(formula, Formula):
        raise MitlkitError(f"compile_tba needs a formula, got {type(formula).__name__}")
    nnf = prepare(formula)
    product = _Product(nnf, _max_groups, max_locations)
    if reduce and len(product.clusters) > 1 and product.independent():
        init = product.initial()
        parts = []
        for k in range(len(product.clusters)):
            part = product.cluster_automaton(k, init[1 + k])
            part.reduce()
            parts.append(part)
        auto = _compose(parts)
        if len(auto.locs) > max_locations:
            raise CompileBudgetExceeded(f"the automaton for {nnf} exceeds {max_locations} locations")
    else:
        states, raw, init = product.explore()
        acceptance = product.accepting_sets(states)
        names = {i: product.describe(s) for i, s in enumerate(states)}
        auto = _Automaton(len(states), raw, {init} if init is not None else set(), acceptance, names)
        if reduce:
            auto.reduce()
    roles = {}
    for comp in product.components.values():
        roles.update(comp.clock_roles())
    for x in product.xclocks:
        roles[x] = "time since the previous position (X obligations)"
    return _build(auto, formula, nnf, roles, name, product.scale)


def _build(auto: _Automaton, formula: Formula, nnf: Formula, roles: dict[str, str], name: str,
           scale: int) -> TimedBuchiAutomaton:
    # locations in breadth-first order from the initial ones, named q0, q1, ...
    clocks_used = sorted(auto.clocks(), key=_clock_order)
    clock_name = {c: ("c" if len(clocks_used) == 1 else f"c{k + 1}") for k, c in enumerate(clocks_used)}
    succ: dict[int, set[int]] = {}
    for e in auto.edges:
        succ.setdefault(e[0], set()).add(e[1])
    order: list[int] = []
    seen: set[int] = set()
    queue = deque(sorted(auto.initial))
    seen.update(queue)
    while queue:
        q = queue.popleft()
        order.append(q)
        for t in sorted(succ.get(q, ())):
            if t not in seen:
                seen.add(t)
                queue.append(t)
    order += sorted(auto.locs - seen)
    rank = {q: k for k, q in enumerate(order)}
    loc_name = {q: f"q{k}" for k, q in enumerate(order)}
    ap = formula.atoms()
    made: dict[Bounds, tuple[ClockConstraint, ...]] = {}
    sorted_names: dict[frozenset, tuple] = {}

    def constraints(b: Bounds) -> tuple[ClockConstraint, ...]:
        got = made.get(b)
        if got is None:
            got = made[b] = tuple(sorted(ClockConstraint(clock_name[c], op, Fraction(v, scale))
                                         for c, op, v in _as_constraints(b)))
        return got

    def names(x: frozenset) -> tuple:
        got = sorted_names.get(x)
        if got is None:
            got = sorted_names[x] = tuple(sorted(x))
        return got

    # a deterministic order (frozenset iteration order is not)
    keyed = sorted(((rank[s], rank[t], names(p), names(n), b, names(r)), (s, t, p, n, b, r))
                   for s, t, p, n, b, r in auto.edges)
    edges = [Edge.normalized(loc_name[s], loc_name[t], p, n, constraints(b), frozenset(clock_name[c] for c in r))
             for _, (s, t, p, n, b, r) in keyed]
    acceptance = [frozenset(loc_name[q] for q in a) for a in auto.acceptance]
    locations = tuple(loc_name[q] for q in order)
    acceptance = [a for a in acceptance if a != frozenset(locations)]
    meta = [("formula", str(formula)), ("nnf", str(nnf)), ("construction", "compositional, docs/compiler.md")]
    meta += [(f"clock {clock_name[c]}", roles.get(c, c)) for c in clocks_used]
    meta += [(f"location {loc_name[q]}", auto.names.get(q, "")) for q in order]
    if not locations:  # unsatisfiable: one location without edges accepts nothing
        return TimedBuchiAutomaton(("q0",), frozenset({"q0"}), (), (), ap, (frozenset(),), (), name, tuple(meta))
    return TimedBuchiAutomaton(
        locations, frozenset(loc_name[q] for q in auto.initial), tuple(clock_name[c] for c in clocks_used),
        tuple(edges), ap, tuple(acceptance), (), name, tuple(meta))


_CLOCK = re.compile(r"([URX])(\d+)([fl])(\d+)")


def _clock_order(c: str):
    """X clocks first, then the components' clocks in order of creation, slots in order."""
    m = _CLOCK.fullmatch(c)
    if not m:
        return (0, c)
    return (1, m.group(1), int(m.group(2)), int(m.group(4)), m.group(3))
