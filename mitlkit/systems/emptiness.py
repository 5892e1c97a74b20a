"""Discrete-clock generalized-Büchi emptiness of a Büchi WTS, returning accepting lassos as `Run`s.

Engine: an iterative (no recursion) on-the-fly SCC search after Couvreur (1999), over the integer
codes of `mitlkit.systems.product.BuchiWTS`. Each candidate-SCC root carries the union of the
acceptance masks of its states plus a "has a cycle" bit (set when an edge closes a cycle inside the
candidate); a candidate whose mask is complete is a non-trivial SCC meeting every acceptance set,
i.e. it holds an accepting lasso. Strategies (`strategy=`):
  "first"         stop at the first accepting SCC found; prefix = the DFS path to its root, cycle =
                  shortest-step legs inside the SCC through every acceptance set and back;
  "fewest_steps"  explore everything, then a breadth-first prefix to the nearest state of an
                  accepting SCC and from there a cycle of fewest steps (per leg: nearest state of a
                  not yet visited acceptance set, then back; exact for ≤ 1 acceptance set);
  "least_time"    as above with Dijkstra on the scaled weights (prefix of least total time, then
                  the cycle of least duration by the same legs).
`horizon_steps` / `horizon_time` first collect the states reachable within that many steps /
that much time (breadth-first / Dijkstra) and restrict the search to them.

Engines (`engine=`): "dfs" is the on-the-fly Couvreur search above (pure Python over integer
codes; it stops at the first accepting SCC, so it is the one for "first"). "batch" explores the
reachable product breadth-first a whole layer at a time with numpy (`BuchiWTS.explore_arrays`:
WTS states expanded once each through the protocol, automaton steps as table lookups), then takes
SCCs with `scipy.sparse.csgraph.connected_components` and the prefix and cycle legs with its
Dijkstra; it is several times faster per state but always explores everything (up to the step
horizon). "auto" (default) uses "dfs" for "first" and for time horizons, "batch" otherwise.
"hybrid" runs "dfs" with a budget of HYBRID_DFS_STATES states and, if that is not enough, "batch"
(for "first" searches of products that may well be empty, e.g. a planner's).

Before a `Run` is returned it is re-checked independently of the product tables: each automaton's
location run is replayed with exact rational clocks against the `TimedBuchiAutomaton` itself
(prefix and two cycle iterations, acceptance sets met on the cycle), each automaton accepts its
word by `tba.accepts` (when `mitlkit.automata.acceptance` is available), and each given formula
holds on its word by the reference semantics. A mismatch raises `InternalCheckError`.

API: `search(product, ...) -> Run | None` on a `BuchiWTS`; `find_run(wts, spec, ...)` builds the
product from a formula (text or AST, compiled by `mitlkit.automata.compile.compile_tba`), a TBA, or a
list of them (one acceptance condition per automaton: generalized Büchi). `SearchBudgetExceeded`
(with `.stats`) is raised when more than `max_states` product states would be stored (the batch
engine checks after each breadth-first layer). Every search leaves its `SearchStats` in
`product.last_stats`, also when it returns None (then `complete` says whether that is a proof).
"""
from __future__ import annotations

import heapq
import time
from collections import deque
from fractions import Fraction
from typing import Callable, Sequence

from ..automata.tba import TimedBuchiAutomaton
from ..errors import InputError, InternalCheckError, SearchBudgetExceeded
from ..logic.ast import Formula
from ..logic.words import LassoWord
from ..progress import progress_bar
from .product import INF, BuchiWTS, Projection
from .run import Run, SearchStats
from .wts import TransitionSystem

STRATEGIES = ("first", "fewest_steps", "least_time")
ENGINES = ("auto", "dfs", "batch", "hybrid")
HYBRID_DFS_STATES = 100_000  # the hybrid engine's on-the-fly budget before it switches to batch


class _Counter:
    """Mutable statistics while a search runs (frozen into `SearchStats` at the end)."""

    def __init__(self, strategy: str, max_states: int | None, progress: bool, label: str, product=None):
        self.t0 = time.perf_counter()
        self.product = product
        self.frozen: SearchStats | None = None
        self.states = 0
        self.transitions = 0
        self.depths: list[int] = []
        self.strategy = strategy
        self.max_states = max_states
        self.bar = progress_bar(label, total=max_states, unit="states") if progress else None
        self.reported = 0

    def freeze(self, complete: bool) -> SearchStats:
        if self.bar is not None:
            self.bar.update(self.states - self.reported)
            self.reported = self.states
            self.bar.close()
            self.bar = None
        self.frozen = SearchStats(self.states, self.transitions, tuple(self.depths), time.perf_counter() - self.t0,
                                  self.strategy, complete)
        if self.product is not None:
            self.product.last_stats = self.frozen
        return self.frozen

    def over_budget(self, where: str) -> SearchBudgetExceeded:
        stats = self.freeze(False)
        return SearchBudgetExceeded(
            f"{where}: state budget of {self.max_states} product states exhausted after "
            f"{stats.transitions} transitions in {stats.seconds:.2f} s; no verdict (raise max_states / --max-states, "
            f"or bound the search with a horizon)", stats)

    def tick(self) -> None:
        if self.bar is not None:
            self.bar.update(self.states - self.reported)
            self.reported = self.states


# -- the SCC search --------------------------------------------------------------------------------
def _scc_search(initial: Sequence[int], succ: Callable[[int], list[int]], mask_of: Callable[[int], int],
                full: int, cnt: _Counter, stop_first: bool, where: str):
    """Couvreur's iterative SCC search. Returns (path, scc) at the first accepting SCC if
    `stop_first`, else a dict code -> accepting SCC id over all states of accepting SCCs."""
    cyc = full + 1  # the cycle bit sits above the acceptance bits
    want = full | cyc
    H: dict[int, int] = {}
    roots_n: list[int] = []
    roots_m: list[int] = []
    active: list[int] = []
    todo_c: list[int] = []
    todo_i: list = []
    depths = cnt.depths
    limit = cnt.max_states if cnt.max_states is not None else -1
    accepting: dict[int, int] = {}
    n_acc = 0
    count = 0
    trans = 0
    tick = 1 << 15
    for init in initial:
        if init in H:
            continue
        count += 1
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
                        cnt.states, cnt.transitions = count - 1, trans
                        raise cnt.over_budget(where)
                    if not count & (tick - 1):
                        cnt.states = count
                        cnt.tick()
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
                        cnt.states, cnt.transitions = count, trans
                        r = roots_n[-1]
                        k = len(active) - 1
                        while k > 0 and H[active[k - 1]] >= r:
                            k -= 1
                        path = list(todo_c)
                        start = next(j for j, c in enumerate(path) if H[c] == r)
                        return path[:start + 1], set(active[k:])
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
    cnt.states, cnt.transitions = count, trans
    return None if stop_first else accepting


# -- shortest paths and cycles ---------------------------------------------------------------------
def shortest_path(start: int, is_target: Callable[[int], bool], wsucc: Callable[[int], list[tuple[int, int]]],
                  allowed: Callable[[int], bool], weighted: bool, min_one: bool) -> list[int] | None:
    """A shortest (steps, or scaled time if `weighted`) path start..target inside `allowed`."""
    parent: dict[int, int | None] = {}
    if not weighted:
        q = deque()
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
    dist: dict[int, int] = {}
    heap: list[tuple[int, int, int, int | None]] = []
    seq = 0
    if min_one:
        for t, w in wsucc(start):
            if allowed(t):
                heap.append((w, seq, t, None))
                seq += 1
        heapq.heapify(heap)
    else:
        heap.append((0, 0, start, None))
    done: set[int] = set()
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


def _unwind(c: int, parent: dict, first: int | None) -> list[int]:
    out = [c]
    while parent[c] is not None:
        c = parent[c]
        out.append(c)
    if first is not None:
        out.append(first)
    out.reverse()
    return out


def accepting_cycle(x: int, inside: Callable[[int], bool], wsucc, mask_of, full: int, weighted: bool) -> list[int]:
    """A cycle from `x` back to `x` inside one SCC meeting every acceptance set (states, x first)."""
    covered = mask_of(x)
    path = [x]
    cur = x
    while covered & full != full:
        missing = full & ~covered
        leg = shortest_path(cur, lambda c: bool(mask_of(c) & missing), wsucc, inside, weighted, min_one=False)
        if leg is None:  # pragma: no cover - the SCC meets every set
            raise InternalCheckError("accepting SCC without a path to a missing acceptance set")
        path += leg[1:]
        cur = leg[-1]
        covered |= mask_of(cur)
    back = shortest_path(cur, lambda c: c == x, wsucc, inside, weighted, min_one=True)
    if back is None:  # pragma: no cover - x and cur lie in one SCC
        raise InternalCheckError("accepting SCC without a cycle back to its entry state")
    path += back[1:-1]
    return path


# -- horizon -------------------------------------------------------------------------------------
def _horizon(product: BuchiWTS, initial: list[int], steps: int | None, time_limit, cnt: _Counter, where: str) -> set[int]:
    """States reachable within `steps` steps (breadth-first) or within `time_limit` time (Dijkstra)."""
    seen: set[int] = set()
    budget = cnt.max_states

    def add(c: int) -> None:
        seen.add(c)
        if budget is not None and len(seen) > budget:
            cnt.states = len(seen) - 1
            raise cnt.over_budget(where)

    if time_limit is None:
        frontier = list(dict.fromkeys(initial))
        for c in frontier:
            add(c)
        for _ in range(steps):
            nxt = []
            for c in frontier:
                for t in product.successor_codes(c):
                    if t not in seen:
                        add(t)
                        nxt.append(t)
            frontier = nxt
        return seen
    limit = Fraction(time_limit) * product.scale
    dist = {c: 0 for c in initial}
    heap = [(0, c) for c in dist]
    heapq.heapify(heap)
    while heap:
        d, c = heapq.heappop(heap)
        if c in seen:
            continue
        add(c)
        for t, w in product.weighted_successors(c):
            nd = d + w
            if nd <= limit and t not in seen and nd < dist.get(t, nd + 1):
                dist[t] = nd
                heapq.heappush(heap, (nd, t))
    return seen


# -- the search ------------------------------------------------------------------------------------
def search(product: BuchiWTS, *, strategy: str = "first", horizon_steps: int | None = None, horizon_time=None,
           max_states: int | None = None, progress: bool = False,
           formulas: Sequence[Formula | None] | None = None, check: bool = True, engine: str = "auto") -> Run | None:
    """An accepting lasso of `product` (see the module docstring), or None if there is none."""
    if strategy not in STRATEGIES:
        raise InputError("strategy", f"unknown strategy {strategy!r} (one of {', '.join(STRATEGIES)})")
    if engine not in ENGINES:
        raise InputError("engine", f"unknown engine {engine!r} (one of {', '.join(ENGINES)})")
    if max_states is not None and max_states < 1:
        raise InputError("max_states", f"must be a positive integer, got {max_states}")
    if horizon_steps is not None and horizon_steps < 0:
        raise InputError("horizon_steps", f"must be non-negative, got {horizon_steps}")
    if horizon_time is not None and Fraction(horizon_time) < 0:
        raise InputError("horizon_time", f"must be non-negative, got {horizon_time}")
    if horizon_time is not None and horizon_steps is not None:
        raise InputError("horizon_time", "give a time horizon or a step horizon, not both")
    where = f"search of {product.name}"
    cnt = _Counter(strategy, max_states, progress, product.name, product)
    initial = product.initial_codes()
    succ = product.successor_function()
    wsucc = product.weighted_successors
    allowed: Callable[[int], bool] = lambda c: True  # noqa: E731
    if horizon_steps is not None or horizon_time is not None:
        region = _horizon(product, initial, horizon_steps, horizon_time, cnt, where)
        allowed = region.__contains__
        succ = lambda c: [t for t in product.successor_codes(c) if t in region]  # noqa: E731
        wsucc = lambda c: [(t, w) for t, w in product.weighted_successors(c) if t in region]  # noqa: E731
    if engine == "hybrid" and horizon_time is None and product.batch_ok():
        small = HYBRID_DFS_STATES if max_states is None else min(max_states, HYBRID_DFS_STATES)
        try:
            return search(product, strategy=strategy, horizon_steps=horizon_steps, max_states=small, progress=progress,
                          formulas=formulas, check=check, engine="dfs")
        except SearchBudgetExceeded:
            if small == max_states:
                raise
        return search(product, strategy=strategy, horizon_steps=horizon_steps, max_states=max_states, progress=progress,
                      formulas=formulas, check=check, engine="batch")
    if engine in ("auto", "hybrid"):
        engine = "dfs" if strategy == "first" or horizon_time is not None or not product.batch_ok() else "batch"
    if engine == "batch":
        if horizon_time is not None:
            raise InputError("engine", "the batch engine takes a step horizon only; use engine='dfs' for horizon_time")
        found = _batch_search(product, strategy, horizon_steps, cnt, where)
        if found is None:
            return None
        prefix, cyc, stats = found
        return build_run(product, prefix, cyc, stats, formulas=formulas, check=check)
    mask_of = product.mask_function()
    full = product.full_mask
    if strategy == "first":
        found = _scc_search(initial, succ, mask_of, full, cnt, True, where)
        if found is None:
            cnt.freeze(True)
            return None
        path, scc = found
        root = path[-1]
        cyc = accepting_cycle(root, scc.__contains__, wsucc, mask_of, full, weighted=False)
        prefix = path[:-1]
        stats = cnt.freeze(False)
    else:
        acc = _scc_search(initial, succ, mask_of, full, cnt, False, where)
        if not acc:
            cnt.freeze(True)
            return None
        weighted = strategy == "least_time"
        best = None
        starts = [c for c in initial]
        for c0 in starts:  # the nearest accepting-SCC state over all initial states
            p = shortest_path(c0, acc.__contains__, wsucc, allowed, weighted, min_one=False)
            if p is not None:
                cost = len(p) if not weighted else _cost(product, p)
                if best is None or cost < best[0]:
                    best = (cost, p)
        if best is None:  # pragma: no cover - accepting SCCs are reachable by construction
            raise InternalCheckError("accepting SCC not reachable from an initial state")
        p = best[1]
        x = p[-1]
        sid = acc[x]
        cyc = accepting_cycle(x, lambda c: acc.get(c) == sid, wsucc, mask_of, full, weighted)
        prefix = p[:-1]
        stats = cnt.freeze(True)
    return build_run(product, prefix, cyc, stats, formulas=formulas, check=check)


# -- the batch engine ------------------------------------------------------------------------------
def _batch_search(product: BuchiWTS, strategy: str, horizon_steps: int | None, cnt: _Counter, where: str):
    """Exhaustive search on numpy arrays: vectorized BFS, scipy SCCs, Dijkstra prefix and cycle legs.
    Returns (prefix codes, cycle codes, stats) or None (stats are then complete)."""
    import numpy as np
    from scipy.sparse import csr_matrix
    from scipy.sparse.csgraph import connected_components, dijkstra

    def layer(n: int) -> None:
        cnt.states = n
        cnt.tick()

    try:
        ex = product.explore_arrays(max_states=cnt.max_states, max_depth=horizon_steps, on_layer=layer)
    except SearchBudgetExceeded as e:
        info = e.stats if isinstance(e.stats, dict) else {}
        cnt.states = int(info.get("states", cnt.states))
        cnt.depths[:] = list(info.get("depth_counts", ()))
        raise cnt.over_budget(where) from None
    n = len(ex.codes)
    cnt.states, cnt.transitions = n, len(ex.src)
    cnt.depths[:] = list(ex.depth_counts)
    if n == 0:
        cnt.freeze(True)
        return None
    weighted = strategy == "least_time"
    src, dst, w = ex.src, ex.dst, ex.w
    if weighted and product.parallel_weights:  # keep the lightest of repeated edges (csr would add them)
        key = src.astype(np.int64) * n + dst
        order = np.lexsort((w, key))
        ks = key[order]
        first = np.ones(len(ks), dtype=bool)
        first[1:] = ks[1:] != ks[:-1]
        sel = order[first]
        src, dst, w = src[sel], dst[sel], w[sel]
        del key, order, ks, first, sel
    data = w.astype(np.float64) if weighted else np.ones(len(src), dtype=np.float32)
    g = csr_matrix((data, (src, dst)), shape=(n, n))
    del data
    ncomp, labels = connected_components(g, directed=True, connection="strong")
    cyclic = np.bincount(labels, minlength=ncomp) > 1
    loops = src == dst
    cyclic[labels[src[loops]]] = True
    masks = product.mask_array(ex.codes)
    ok = cyclic
    for j in range(product.full_mask.bit_length()):
        has = np.zeros(ncomp, dtype=bool)
        has[labels[((masks >> j) & 1) == 1]] = True
        ok &= has
    if not ok.any():
        cnt.freeze(ex.complete)
        return None
    good = ok[labels]
    starts = list(range(ex.n_initial))
    if weighted:
        dist, pred, _ = dijkstra(g, directed=True, indices=np.arange(ex.n_initial), return_predecessors=True,
                                 min_only=True)
        cand = np.nonzero(good & np.isfinite(dist))[0]
        x = int(cand[np.argmin(dist[cand])])
        prefix = _unwind_pred(pred, x)
    else:  # breadth-first: the first good state in BFS order is a nearest one
        prefix = None
        for s0 in starts:
            p = _bfs_path(g, s0, good)
            if p is not None and (prefix is None or len(p) < len(prefix)):
                prefix = p
        x = prefix[-1]
    # paths between states of one SCC stay inside it: the legs run on the whole graph
    inside = labels == labels[x]
    cyc = _batch_cycle(g, x, np.where(inside, masks, 0), product.full_mask, weighted)
    stats = cnt.freeze(ex.complete)
    codes = ex.codes
    return ([int(codes[i]) for i in prefix[:-1]], [int(codes[i]) for i in cyc], stats)


def _bfs_path(g, start: int, target) -> list[int] | None:
    """A fewest-steps path from `start` to a node with `target[node]` (possibly start itself)."""
    import numpy as np
    from scipy.sparse.csgraph import breadth_first_order

    order, pred = breadth_first_order(g, start, directed=True, return_predecessors=True)
    hit = np.nonzero(target[order])[0]
    if not len(hit):
        return None
    return _unwind_pred(pred, int(order[hit[0]]))


def _unwind_pred(pred, t: int) -> list[int]:
    out = [t]
    while pred[t] >= 0:
        t = int(pred[t])
        out.append(t)
    out.reverse()
    return out


def _batch_cycle(g, x: int, lmask, full: int, weighted: bool) -> list[int]:
    """Cycle legs through x inside x's SCC (`lmask` is 0 outside it): nearest state of a missing
    acceptance set, repeatedly, then the shortest way back to x (at least one step)."""
    import numpy as np
    from scipy.sparse.csgraph import dijkstra

    def leg(src: int, target) -> list[int]:
        if not weighted:
            p = _bfs_path(g, src, target)
        else:
            d, pr = dijkstra(g, directed=True, indices=src, return_predecessors=True)
            cands = np.nonzero(target & np.isfinite(d))[0]
            p = _unwind_pred(pr, int(cands[np.argmin(d[cands])])) if len(cands) else None
        if p is None:  # pragma: no cover - x's SCC meets every set and is strongly connected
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
        from scipy.sparse.csgraph import breadth_first_order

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
    return [x] + best[1][:-1]


def _cost(product: BuchiWTS, path: list[int]) -> int:
    return sum(min(w for _, w in product.steps(a, b)) for a, b in zip(path, path[1:]))


# -- runs ------------------------------------------------------------------------------------------
def build_run(product: BuchiWTS, prefix: Sequence[int], cycle: Sequence[int], stats: SearchStats, *,
              formulas: Sequence[Formula | None] | None = None, check: bool = True) -> Run:
    """The `Run` of the product lasso `prefix · cycle^ω` (codes), re-checked before it is returned."""
    prefix, cycle = list(prefix), list(cycle)
    k = len(product.automata)
    codes = prefix + cycle
    weights, actions = _steps(product, codes, cycle[0])
    if any(product.subset_letters):
        # with chosen services the loop-entry letter may depend on the predecessor: unroll once
        entry_pre = _chosen_letters(product, codes, weights, len(prefix))
        entry_loop = _chosen_letters(product, codes + [cycle[0]], weights + [weights[-1]], len(codes))
        if entry_pre != entry_loop:
            prefix = prefix + cycle
            codes = prefix + cycle
            weights, actions = _steps(product, codes, cycle[0])
    m = len(prefix)
    times = [Fraction(0)]
    for w in weights[:-1]:
        times.append(times[-1] + Fraction(w, product.scale))
    period = sum((Fraction(w, product.scale) for w in weights[m:]), Fraction(0))
    states = tuple(product.wts_state(c) for c in codes)
    labels = [frozenset(product.ts.label(s)) for s in states]
    word = _lasso(times, labels, m, period)
    auto_words = []
    for i in range(k):
        if product.subset_letters[i]:
            letters = [product.edge_taken(i, codes[j - 1] if j else None, codes[j], weights[j - 1] if j else None).positive
                       for j in range(len(codes))]
        else:
            letters = [frozenset(product.projections[i](s)) for s in states]
        auto_words.append(_lasso(times, letters, m, period))
    decoded = [product.decode(c) for c in codes]
    locations = tuple(tuple(d[1][i][0] for d in decoded) for i in range(k))
    valuations = tuple(tuple(d[1][i][1] for d in decoded) for i in range(k))
    run = Run(tuple(decoded[:m]), tuple(decoded[m:]), states, tuple(actions), tuple(times), period, word,
              tuple(auto_words), locations, valuations, tuple(a.name for a in product.tbas), stats)
    if check:
        recheck(product, run, formulas)
    return run


def _steps(product: BuchiWTS, codes: list[int], back: int) -> tuple[list[int], list[object]]:
    weights, actions = [], []
    for j, c in enumerate(codes):
        nxt = codes[j + 1] if j + 1 < len(codes) else back
        options = product.steps(c, nxt)
        if not options:  # pragma: no cover - search invariant
            raise InternalCheckError(f"lasso step {j} is not a product transition")
        action, w = min(options, key=lambda o: o[1])
        weights.append(w)
        actions.append(action)
    return weights, actions


def _chosen_letters(product: BuchiWTS, codes: list[int], weights: list[int], j: int) -> tuple:
    return tuple(product.edge_taken(i, codes[j - 1] if j else None, codes[j], weights[j - 1] if j else None).positive
                 if product.subset_letters[i] else None for i in range(len(product.automata)))


def _lasso(times: list[Fraction], letters: list[frozenset], m: int, period: Fraction) -> LassoWord:
    entries = list(zip(times, letters))
    return LassoWord(tuple(entries[:m]), tuple(entries[m:]), period)


def recheck(product: BuchiWTS, run: Run, formulas: Sequence[Formula | None] | None = None) -> None:
    """Re-check a run independently of the product tables; raise `InternalCheckError` on a mismatch."""
    for i, tba in enumerate(product.tbas):
        word = run.automaton_words[i]
        _replay(tba, word, run.locations[i], run.valuations[i], run.loop_start, product.automata[i].caps, product.scale)
        if not product.subset_letters[i] and not all(
                word.letter(j) == frozenset(product.projections[i](s)) for j, s in enumerate(run.states)):
            raise InternalCheckError(f"automaton {tba.name}: witness letters differ from the projection")
        if product.subset_letters[i] and not all(
                word.letter(j) <= frozenset(product.projections[i](s)) for j, s in enumerate(run.states)):
            raise InternalCheckError(f"automaton {tba.name}: chosen services are not a subset of the label")
        accepts = _acceptance()
        if accepts is not None and not accepts(tba, word):
            raise InternalCheckError(f"automaton {tba.name} rejects the witness word {word.to_json()}")
    if formulas is not None:
        from ..logic.semantics import evaluate

        for i, f in enumerate(formulas):
            if f is not None and not evaluate(f, run.automaton_words[i]):
                raise InternalCheckError(f"the witness word {run.automaton_words[i].to_json()} violates {f}")


def _acceptance():
    try:
        from ..automata.acceptance import accepts
    except ImportError:
        return None
    return accepts


def _replay(tba: TimedBuchiAutomaton, word: LassoWord, locations, valuations, m: int, caps, scale: int) -> None:
    """Replay the location run with exact clocks over the prefix and two loop iterations."""
    n = len(locations)
    k = n - m
    clocks = tba.clocks
    val = {c: Fraction(0) for c in clocks}
    prev = None
    for pos in range(m + 2 * k):
        j = pos if pos < m else m + (pos - m) % k
        letter = word.letter(pos)
        if pos:
            dt = word.time(pos) - word.time(pos - 1)
            val = {c: v + dt for c, v in val.items()}
            if not all(c.holds(val[c.clock]) for c in tba.invariant(prev)):
                raise InternalCheckError(f"automaton {tba.name}: invariant of {prev} fails before position {pos}")
            sources = [prev]
        else:
            sources = sorted(tba.initial)
        target = locations[j]
        ok = None
        for q in sources:
            for e in tba.out_edges(q):
                if e.target != target or not e.reads(letter) or not e.clocks_allow(val):
                    continue
                v2 = {c: (Fraction(0) if c in e.resets else v) for c, v in val.items()}
                if not all(c.holds(v2[c.clock]) for c in tba.invariant(target)):
                    continue
                capped = tuple(INF if v2[c] * scale > cap else v2[c] for c, cap in zip(clocks, caps))
                if capped == tuple(valuations[j]):
                    ok = v2
                    break
            if ok is not None:
                break
        if ok is None:
            raise InternalCheckError(f"automaton {tba.name}: no edge into {target} at position {pos} of the witness")
        val = ok
        prev = target
    loop_locs = set(locations[m:])
    for acc in tba.acceptance:
        if not acc & loop_locs:
            raise InternalCheckError(f"automaton {tba.name}: the witness cycle misses an acceptance set")


# -- the one-call API ------------------------------------------------------------------------------
def find_run(wts: TransitionSystem, formula_or_tba, *, projections: Sequence[Projection | None] | None = None,
             subset_letters: bool | Sequence[bool] = False, strategy: str = "first", time_scale: int | None = None,
             horizon_steps: int | None = None, horizon_time=None, max_states: int | None = None,
             progress: bool = False, check: bool = True, engine: str = "auto") -> Run | None:
    """A run of `wts` accepted by the automaton of each spec (formula text, `Formula` or TBA; a list
    for several at once, each with its own acceptance sets and projection), or None if none exists."""
    specs = formula_or_tba if isinstance(formula_or_tba, (list, tuple)) else [formula_or_tba]
    if not specs:
        raise InputError("formula", "no formula or automaton given")
    automata, formulas = [], []
    for k, spec in enumerate(specs):
        tba, f = to_automaton(spec, where=f"formula[{k}]" if len(specs) > 1 else "formula")
        automata.append(tba)
        formulas.append(f)
    product = BuchiWTS(wts, automata, projections, subset_letters=subset_letters, time_scale=time_scale)
    return search(product, strategy=strategy, horizon_steps=horizon_steps, horizon_time=horizon_time,
                  max_states=max_states, progress=progress, formulas=formulas, check=check, engine=engine)


def to_automaton(spec, where: str = "formula") -> tuple[TimedBuchiAutomaton, Formula | None]:
    """(TBA, formula or None) for a formula text, a `Formula` or a TBA."""
    if isinstance(spec, TimedBuchiAutomaton):
        return spec, None
    if isinstance(spec, str):
        from ..logic.parser import parse

        spec = parse(spec)
    if isinstance(spec, Formula):
        from ..automata.compile import compile_tba

        return compile_tba(spec), spec
    raise InputError(where, f"expected a formula or a TimedBuchiAutomaton, got {type(spec).__name__}")


def reachable_states(product: BuchiWTS, max_states: int | None = None) -> int:
    """Number of reachable product states (an exhaustive breadth-first count; for benchmarks)."""
    seen = set(product.initial_codes())
    frontier = list(seen)
    succ = product.successor_codes
    while frontier:
        nxt = []
        for c in frontier:
            for t in succ(c):
                if t not in seen:
                    seen.add(t)
                    nxt.append(t)
                    if max_states is not None and len(seen) > max_states:
                        raise SearchBudgetExceeded(f"more than {max_states} reachable product states", {"states": len(seen)})
        frontier = nxt
    return len(seen)

