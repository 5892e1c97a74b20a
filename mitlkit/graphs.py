"""The graph toolbox of mitlkit: strongly connected components, accepting cycles, paths, closures.

Every graph algorithm of the package lives here, so that the Büchi-emptiness searches of the
product (`mitlkit.systems.emptiness`), of one automaton on one word (`mitlkit.automata.acceptance`),
of the compiler's pruning and of the planner share one implementation each:

- on the fly (the graph is generated while it is searched, states are any hashable values):
  `couvreur_search` (Couvreur's iterative generalized-Büchi SCC search, stopping at the first
  accepting SCC or listing all of them), `shortest_path` (breadth-first or Dijkstra inside a
  predicate), `accepting_cycle` (legs through every acceptance set and back), `closure`
  (everything reachable from a set);
- `live_states` (the states where an infinite path starts) of an explicit graph;
- explicit graphs as successor lists over ids `0..n-1`: `strongly_connected_components`
  (iterative Tarjan or scipy by size), `accepting_components` (non-trivial SCCs meeting every acceptance set);
- sparse matrices (the batch engine's numpy graphs): `csr_accepting_sccs` (scipy's SCCs),
  `csr_bfs_path`, `csr_accepting_cycle`, `unwind_predecessors`.

Why not networkx/scipy everywhere: `benchmarks/bench_emptiness.py --graphs` measures them on
random successor lists (CPU time, 2-core machine): networkx is 5–11 times slower than the
iterative Tarjan below at every size; scipy's C SCCs, including building the sparse matrix from
Python lists, are 2.2 times slower than it at 100 ids, even at 300, 2.5 times faster at 10,000
and 4.5 times faster at 300,000. So explicit graphs use Tarjan under `SCIPY_FROM` ids and scipy above, and the batch
engine, whose graph already is a sparse matrix, uses scipy directly. The on-the-fly searches
cannot use either library (the graph does not exist before the search, and the first accepting
SCC usually ends the search long before the whole graph is known), hence one iterative Couvreur
search. Nothing here recurses: graphs with millions of states are fine.

Acceptance is given by masks: `mask_of(state)` is an int whose bit j says the state belongs to
acceptance set j, and `full` has one bit per set (0: no sets, every infinite run accepts);
masks hold no bits outside `full`.

Examples:
    >>> succ = {0: [1], 1: [2], 2: [1, 3], 3: []}
    >>> found = couvreur_search([0], succ.__getitem__, lambda s: 1 if s == 2 else 0, 1, stop_first=True)
    >>> found.path, sorted(found.scc)
    ([0, 1], [1, 2])
    >>> sorted(sorted(c) for c in strongly_connected_components([[1], [2], [1, 3], []]))
    [[0], [1, 2], [3]]
    >>> accepting_cycle(1, {1, 2}.__contains__, lambda s: [(t, 1) for t in succ[s]], lambda s: s == 2, 1, False)
    [1, 2]
"""
from __future__ import annotations

import heapq
from collections import deque
from dataclasses import dataclass, field
from typing import Callable, Hashable, Iterable, Sequence

from .errors import InternalCheckError, SearchBudgetExceeded

__all__ = ["SCCSearch", "couvreur_search", "shortest_path", "accepting_cycle", "closure", "live_states",
           "strongly_connected_components", "tarjan_components", "scipy_components", "accepting_components", "csr_accepting_sccs", "csr_bfs_path", "csr_accepting_cycle",
           "unwind_predecessors"]

State = Hashable
Successors = Callable[[State], Iterable[State]]
WeightedSuccessors = Callable[[State], Iterable[tuple[State, int]]]


# -- on the fly: Couvreur's SCC search ----------------------------------------------------------------
@dataclass
class SCCSearch:
    """What `couvreur_search` found and how much it looked at.

    With `stop_first`: `path` (the DFS stack from an initial state to the root of the first
    accepting SCC, the root last) and `scc` (the states of that candidate SCC seen so far: all in
    one SCC that meets every acceptance set) or both None when there is none. Without: `accepting`
    maps every state of every accepting SCC to the SCC's number (1, 2, ...). `states` counts the
    states stored, `transitions` the successors generated, `depth_counts[d]` the states first
    reached at DFS depth d.
    """

    path: list | None = None
    scc: set | None = None
    accepting: dict = field(default_factory=dict)
    states: int = 0
    transitions: int = 0
    depth_counts: list[int] = field(default_factory=list)

    def counts(self) -> dict:
        """The statistics as a plain mapping (the `stats` of a budget exception)."""
        return {"states": self.states, "transitions": self.transitions, "depth_counts": list(self.depth_counts)}


def couvreur_search(initial: Iterable[State], succ: Successors, mask_of: Callable[[State], int], full: int, *,
                    stop_first: bool, max_states: int | None = None,
                    on_progress: Callable[[SCCSearch], None] | None = None, every: int = 4096) -> SCCSearch:
    """Couvreur's (1999) iterative on-the-fly generalized-Büchi SCC search.

    Each candidate-SCC root carries the union of its states' masks plus a "has a cycle" bit, set
    when an edge closes a cycle inside the candidate; a candidate whose mask is complete is a
    non-trivial SCC meeting every acceptance set, i.e. it holds an accepting lasso. With
    `stop_first` the search stops there; otherwise it explores everything reachable and records
    the states of every accepting SCC. `on_progress(result)` is called every `every` new states
    (progress bars, memory budgets; it may raise to stop the search).

    Raises:
        SearchBudgetExceeded: more than `max_states` states would be stored (its `stats` is
            `SCCSearch.counts()` at that moment, `limit` is `max_states`).
    """
    out = SCCSearch()
    cyc = full + 1  # the cycle bit sits above the acceptance bits
    want = full | cyc
    H: dict = {}  # DFS number while on the stack of candidates, 0 once its SCC is complete
    roots_n: list[int] = []
    roots_m: list[int] = []
    active: list = []
    todo_c: list = []
    todo_i: list = []
    depths = out.depth_counts
    limit = max_states if max_states is not None else -1
    accepting = out.accepting
    n_acc = 0
    count = 0
    trans = 0
    tick = max(1, every)

    def over() -> SearchBudgetExceeded:
        out.states, out.transitions = count - 1, trans
        return SearchBudgetExceeded(f"more than {max_states} states", out.counts(), limit=max_states)

    for init in initial:
        if init in H:
            continue
        count += 1
        if count == limit + 1:
            raise over()
        H[init] = count
        roots_n.append(count)
        roots_m.append(mask_of(init))
        active.append(init)
        todo_c.append(init)
        lst = succ(init)
        trans += len(lst)
        todo_i.append(iter(lst))
        if not depths:
            depths.append(0)
        depths[0] += 1
        while todo_i:
            for t in todo_i[-1]:  # resumes where this state's successor iterator stopped
                h = H.get(t)
                if h is None:
                    count += 1
                    if count == limit + 1:
                        raise over()
                    if on_progress is not None and not count % tick:
                        out.states, out.transitions = count, trans
                        on_progress(out)
                    H[t] = count
                    roots_n.append(count)
                    roots_m.append(mask_of(t))
                    active.append(t)
                    d = len(todo_c)
                    if d == len(depths):
                        depths.append(1)
                    else:
                        depths[d] += 1
                    todo_c.append(t)
                    lst = succ(t)
                    trans += len(lst)
                    todo_i.append(iter(lst))
                    break
                if h:
                    if h < roots_n[-1]:  # t's candidate SCC absorbs the ones above it
                        m = cyc
                        while h < roots_n[-1]:
                            roots_n.pop()
                            m |= roots_m.pop()
                        m |= roots_m[-1]
                    elif roots_m[-1] & cyc:
                        continue
                    else:  # an edge inside the top candidate closes its first cycle
                        m = roots_m[-1] | cyc
                    roots_m[-1] = m
                    if stop_first and m == want:
                        out.states, out.transitions = count, trans
                        r = roots_n[-1]
                        k = len(active) - 1
                        while k > 0 and H[active[k - 1]] >= r:
                            k -= 1
                        path = list(todo_c)
                        start = next(j for j, c in enumerate(path) if H[c] == r)
                        out.path, out.scc = path[:start + 1], set(active[k:])
                        return out
            else:
                c = todo_c.pop()
                todo_i.pop()
                if roots_n[-1] == H[c]:
                    roots_n.pop()
                    good = roots_m.pop() == want
                    if good:
                        n_acc += 1
                    while True:
                        x = active.pop()
                        H[x] = 0
                        if good:
                            accepting[x] = n_acc
                        if x == c:
                            break
    out.states, out.transitions = count, trans
    return out


# -- on the fly: paths, cycles, closures --------------------------------------------------------------
def shortest_path(start: State, is_target: Callable[[State], bool], wsucc: WeightedSuccessors,
                  allowed: Callable[[State], bool], weighted: bool, min_one: bool) -> list | None:
    """A shortest path `start … target` through states with `allowed(state)`, or None.

    Fewest steps (breadth-first) or, if `weighted`, least total weight (Dijkstra on the integer
    weights of `wsucc(state) -> [(successor, weight)]`). With `min_one` the path has at least one
    step (so `start` itself is a target only through a cycle; it is then also the last state).
    """
    parent: dict = {}
    if not weighted:
        q: deque = deque()
        if min_one:
            for t, _ in wsucc(start):
                if allowed(t) and t not in parent:
                    parent[t] = None
                    q.append(t)
        else:
            parent[start] = None
            q.append(start)
        while q:
            c = q.popleft()
            if is_target(c):
                return _unwind(c, parent, start if min_one else None)
            for t, _ in wsucc(c):
                if t not in parent and allowed(t):
                    parent[t] = c
                    q.append(t)
        return None
    dist: dict = {}
    heap: list = []
    seq = 0
    if min_one:
        for t, w in wsucc(start):
            if allowed(t):
                heap.append((w, seq, t, None))
                seq += 1
        heapq.heapify(heap)
    else:
        heap.append((0, 0, start, None))
    done: set = set()
    while heap:
        d, _, c, p = heapq.heappop(heap)
        if c in done:
            continue
        done.add(c)
        parent[c] = p
        if is_target(c):
            return _unwind(c, parent, start if min_one else None)
        for t, w in wsucc(c):
            if t not in done and allowed(t) and d + w < dist.get(t, d + w + 1):
                dist[t] = d + w
                seq += 1
                heapq.heappush(heap, (d + w, seq, t, c))
    return None


def _unwind(c: State, parent: dict, first: State | None) -> list:
    out = [c]
    while parent[c] is not None:
        c = parent[c]
        out.append(c)
    if first is not None:
        out.append(first)
    out.reverse()
    return out


def accepting_cycle(x: State, inside: Callable[[State], bool], wsucc: WeightedSuccessors,
                    mask_of: Callable[[State], int], full: int, weighted: bool) -> list:
    """A cycle from `x` back to `x` inside one SCC meeting every acceptance set (states, `x` first,
    `x` not repeated at the end): shortest legs to the nearest state of a set not yet met, then
    the shortest way back (at least one step).

    Raises:
        InternalCheckError: `inside` is not an SCC meeting every acceptance set through `x`.
    """
    covered = mask_of(x)
    path = [x]
    cur = x
    while covered & full != full:
        missing = full & ~covered
        leg = shortest_path(cur, lambda c: bool(mask_of(c) & missing), wsucc, inside, weighted, min_one=False)
        if leg is None:
            raise InternalCheckError("accepting SCC without a path to a missing acceptance set")
        path += leg[1:]
        cur = leg[-1]
        covered |= mask_of(cur)
    back = shortest_path(cur, lambda c: c == x, wsucc, inside, weighted, min_one=True)
    if back is None:
        raise InternalCheckError("accepting SCC without a cycle back to its entry state")
    path += back[1:-1]
    return path


def live_states(adj: Sequence[Sequence[int]]) -> list[bool]:
    """For each id of the explicit graph `adj`, whether an infinite path starts there (dead ends,
    and states that only reach dead ends, are removed one by one; linear time).

    Examples:
        >>> live_states([[1], [2], [], [3, 2]])
        [False, False, False, True]
    """
    n = len(adj)
    out_degree = [len(set(a)) for a in adj]
    preds: list[list[int]] = [[] for _ in range(n)]
    for v, a in enumerate(adj):
        for t in set(a):
            preds[t].append(v)
    live = [True] * n
    dead = [v for v in range(n) if not out_degree[v]]
    while dead:
        v = dead.pop()
        live[v] = False
        for u in preds[v]:
            out_degree[u] -= 1
            if not out_degree[u]:
                dead.append(u)
    return live


def closure(start: Iterable[State], succ: Successors) -> set:
    """Every state reachable from `start` (including it); pass predecessors to get the states that
    reach `start`."""
    seen = set(start)
    stack = list(seen)
    while stack:
        for t in succ(stack.pop()):
            if t not in seen:
                seen.add(t)
                stack.append(t)
    return seen


# -- explicit graphs -------------------------------------------------------------------------------
SCIPY_FROM = 500  # ids from which scipy's SCCs (with the matrix build) beat the Python Tarjan


def strongly_connected_components(adj: Sequence[Sequence[int]]) -> list[list[int]]:
    """The SCCs of the graph with successor lists `adj` over ids `0..n-1`, in no particular order:
    the iterative Tarjan below for graphs under `SCIPY_FROM` ids, scipy's C implementation above
    (`benchmarks/bench_emptiness.py --graphs`).

    Examples:
        >>> sorted(sorted(c) for c in strongly_connected_components([[1], [0, 2], []]))
        [[0, 1], [2]]
    """
    if len(adj) < SCIPY_FROM:
        return tarjan_components(adj)
    return scipy_components(adj)


def scipy_components(adj: Sequence[Sequence[int]]) -> list[list[int]]:
    """`strongly_connected_components` by `scipy.sparse.csgraph.connected_components` (each
    component in increasing order)."""
    import numpy as np
    from scipy.sparse import csr_matrix
    from scipy.sparse.csgraph import connected_components

    n = len(adj)
    if n == 0:
        return []
    indptr = np.zeros(n + 1, dtype=np.int64)
    np.cumsum(np.fromiter(map(len, adj), dtype=np.int64, count=n), out=indptr[1:])
    indices = np.fromiter((t for a in adj for t in a), dtype=np.int64, count=int(indptr[-1]))
    g = csr_matrix((np.ones(len(indices), dtype=np.int8), indices, indptr), shape=(n, n))
    ncomp, labels = connected_components(g, directed=True, connection="strong")
    order = np.argsort(labels, kind="stable")
    bounds = np.cumsum(np.bincount(labels, minlength=ncomp))[:-1]
    return [part.tolist() for part in np.split(order, bounds)]


def tarjan_components(adj: Sequence[Sequence[int]]) -> list[list[int]]:
    """Tarjan's SCCs, iteratively (no recursion limit), in reverse topological order (a component
    comes before the components that reach it)."""
    n = len(adj)
    index = [-1] * n
    low = [0] * n
    on_stack = [False] * n
    stack: list[int] = []
    comps: list[list[int]] = []
    counter = 0
    for root in range(n):
        if index[root] != -1:
            continue
        work = [(root, 0)]
        index[root] = low[root] = counter
        counter += 1
        stack.append(root)
        on_stack[root] = True
        while work:
            v, k = work[-1]
            if k < len(adj[v]):
                work[-1] = (v, k + 1)
                w = adj[v][k]
                if index[w] == -1:
                    index[w] = low[w] = counter
                    counter += 1
                    stack.append(w)
                    on_stack[w] = True
                    work.append((w, 0))
                elif on_stack[w] and index[w] < low[v]:
                    low[v] = index[w]
                continue
            work.pop()
            if work:
                u = work[-1][0]
                if low[v] < low[u]:
                    low[u] = low[v]
            if low[v] == index[v]:
                comp = []
                while True:
                    w = stack.pop()
                    on_stack[w] = False
                    comp.append(w)
                    if w == v:
                        break
                comps.append(comp)
    return comps


def accepting_components(adj: Sequence[Sequence[int]], mask_of: Callable[[int], int], full: int) -> list[list[int]]:
    """The non-trivial SCCs (more than one state, or a self-loop) whose states' masks cover `full`."""
    found = []
    for comp in strongly_connected_components(adj):
        if len(comp) == 1 and comp[0] not in adj[comp[0]]:
            continue  # a single state without a self-loop carries no infinite run
        seen = 0
        for v in comp:
            seen |= mask_of(v)
            if seen & full == full:
                break
        if seen & full == full:
            found.append(comp)
    return found


# -- sparse matrices (the batch engine) --------------------------------------------------------------
def unwind_predecessors(pred, t: int) -> list[int]:
    """The path to `t` from a scipy predecessor array (negative = no predecessor)."""
    out = [t]
    while pred[t] >= 0:
        t = int(pred[t])
        out.append(t)
    out.reverse()
    return out


def csr_accepting_sccs(g, masks, full: int):
    """(labels, accepting) for the CSR matrix `g` (non-zero entries are edges): `labels[node]` is its
    SCC and `accepting[label]` says the SCC is non-trivial (two nodes or a self-loop) and the
    int64 `masks` of its nodes cover `full`."""
    import numpy as np
    from scipy.sparse.csgraph import connected_components

    ncomp, labels = connected_components(g, directed=True, connection="strong")
    ok = np.bincount(labels, minlength=ncomp) > 1
    ok[labels[g.diagonal() != 0]] = True
    for j in range(full.bit_length()):
        if full >> j & 1:
            has = np.zeros(ncomp, dtype=bool)
            has[labels[((masks >> j) & 1) == 1]] = True
            ok &= has
    return labels, ok


def csr_bfs_path(g, start: int, target) -> list[int] | None:
    """A fewest-steps path in the CSR matrix `g` from `start` to a node with `target[node]`
    (possibly `start` itself), or None."""
    import numpy as np
    from scipy.sparse.csgraph import breadth_first_order

    order, pred = breadth_first_order(g, start, directed=True, return_predecessors=True)
    hit = np.nonzero(target[order])[0]
    if not len(hit):
        return None
    return unwind_predecessors(pred, int(order[hit[0]]))


def csr_accepting_cycle(g, x: int, lmask, full: int, weighted: bool) -> list[int]:
    """`accepting_cycle` on a CSR matrix: cycle legs through `x` inside its SCC (`lmask` holds the
    acceptance masks and is 0 outside that SCC): nearest state of a missing set, repeatedly, then
    the shortest way back to `x` (at least one step). Weights are the matrix entries if `weighted`.

    Raises:
        InternalCheckError: `x`'s SCC does not meet every set.
    """
    import numpy as np
    from scipy.sparse.csgraph import breadth_first_order, dijkstra

    def leg(src: int, target) -> list[int]:
        if not weighted:
            p = csr_bfs_path(g, src, target)
        else:
            d, pr = dijkstra(g, directed=True, indices=src, return_predecessors=True)
            cands = np.nonzero(target & np.isfinite(d))[0]
            p = unwind_predecessors(pr, int(cands[np.argmin(d[cands])])) if len(cands) else None
        if p is None:
            raise InternalCheckError("accepting SCC without the path a cycle needs")
        return p

    covered = int(lmask[x])
    path = [x]
    cur = x
    while covered & full != full:
        p = leg(cur, (lmask & (full & ~covered)) != 0)
        path += p[1:]
        cur = p[-1]
        covered |= int(lmask[cur])
    is_x = np.zeros(g.shape[0], dtype=bool)
    is_x[x] = True
    if cur != x:
        return path + leg(cur, is_x)[1:-1]
    # x itself meets every set: the shortest cycle through x is x -> t, then t's shortest way back,
    # read off one search from x in the reverse graph (its predecessors are next hops towards x)
    gt = g.T.tocsr()
    if weighted:
        d_back, nxt = dijkstra(gt, directed=True, indices=x, return_predecessors=True)
    else:
        _, nxt = breadth_first_order(gt, x, directed=True, return_predecessors=True)
    lo, hi = g.indptr[x], g.indptr[x + 1]
    best = None
    for t, w in zip(g.indices[lo:hi].tolist(), g.data[lo:hi].tolist()):
        if t != x and nxt[t] < 0:
            continue  # t cannot reach x: outside the SCC
        back = [t]
        while back[-1] != x:
            back.append(int(nxt[back[-1]]))
        cost = (w + (d_back[t] if t != x else 0)) if weighted else len(back)
        if best is None or cost < best[0]:
            best = (cost, back)
    if best is None:
        raise InternalCheckError("accepting SCC without a cycle back to its entry state")
    return [x] + best[1][:-1]
