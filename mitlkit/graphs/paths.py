"""Paths on the fly: shortest paths inside a predicate, accepting cycles, closures; and the live
states of an explicit graph."""
from __future__ import annotations

import heapq
from collections import deque
from typing import Callable, Iterable, Sequence

from ..errors import InternalCheckError
from .types import S, Successors, WeightedSuccessors


def shortest_path(start: S, is_target: Callable[[S], bool], wsucc: WeightedSuccessors[S],
                  allowed: Callable[[S], bool], weighted: bool, min_one: bool) -> list[S] | None:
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


def _unwind(c: S, parent: dict, first: S | None) -> list[S]:
    out = [c]
    while parent[c] is not None:
        c = parent[c]
        out.append(c)
    if first is not None:
        out.append(first)
    out.reverse()
    return out


def accepting_cycle(x: S, inside: Callable[[S], bool], wsucc: WeightedSuccessors[S],
                    mask_of: Callable[[S], int], full: int, weighted: bool) -> list[S]:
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


def shortest_accepting_cycle(x: S, inside: Callable[[S], bool], succ: Successors[S],
                             mask_of: Callable[[S], int], full: int) -> list[S] | None:
    """A cycle from `x` back to `x` through states with `inside(state)` meeting every acceptance
    set with the fewest steps (states, `x` first, `x` not repeated at the end), or None: breadth-first
    over (state, sets met so far), so at most 2^k times the states for k sets (`accepting_cycle`'s
    greedy legs are cheaper but not always shortest).

    Examples:
        >>> succ = {0: [1, 2], 1: [0], 2: [3], 3: [0]}
        >>> shortest_accepting_cycle(0, succ.__contains__, succ.__getitem__, lambda s: 1 if s == 3 else 0, 1)
        [0, 2, 3]
        >>> shortest_accepting_cycle(1, succ.__contains__, succ.__getitem__, lambda s: 1 if s == 3 else 0, 1)
        [1, 0, 2, 3, 0]
    """
    memo: dict[S, list[tuple[S, int]]] = {}   # successors inside with their masks, once per state

    def lifted(sm: tuple[S, int]) -> list[tuple[tuple[S, int], int]]:
        s, m = sm
        got = memo.get(s)
        if got is None:
            got = memo[s] = [(t, mask_of(t) & full) for t in succ(s) if inside(t)]
        return [((t, m | mt), 1) for t, mt in got]

    path = shortest_path((x, mask_of(x) & full), lambda sm: sm == (x, full), lifted,
                         lambda sm: True, weighted=False, min_one=True)
    return None if path is None else [sm[0] for sm in path[:-1]]


def shortest_lasso(initial: Iterable[S], succ: Successors[S], allowed: Callable[[S], bool],
                   inside: Callable[[S], bool], entries: Iterable[S], mask_of: Callable[[S], int],
                   full: int, inside_succ: Successors[S] | None = None) -> tuple[list[S], list[S]] | None:
    """The shortest (prefix, cycle) among the lassos entering one accepting SCC (`inside`) at its
    state nearest to an initial state or at one of `entries`: a fewest-steps path through `allowed`
    states from an initial state to the entry (the entry last), then `shortest_accepting_cycle`
    through it inside the SCC (`inside_succ`: the successors inside it, if cheaper than filtering
    `succ`); None when no such lasso exists.

    Examples:
        >>> succ = {0: [4, 1], 1: [5], 5: [2], 2: [3], 3: [2], 4: [3]}
        >>> shortest_lasso([0], succ.__getitem__, succ.__contains__, {2, 3}.__contains__, [2],
        ...                lambda s: 1 if s == 2 else 0, 1)
        ([0, 4, 3], [3, 2])
    """
    first = list(initial)

    def wsucc(s: S | None) -> list[tuple[S | None, int]]:   # None: one virtual source before every initial state
        return [(t, 1) for t in (first if s is None else succ(s))]

    def from_source(target: Callable[[S], bool]) -> list[S] | None:
        """A fewest-steps path through allowed states from an initial state to a target (the target last)."""
        got = shortest_path(None, lambda s: s is not None and target(s), wsucc,
                            lambda s: s is not None and allowed(s), weighted=False, min_one=True)
        return None if got is None else [s for s in got if s is not None]

    best: tuple[list[S], list[S]] | None = None
    nearest = from_source(inside)
    if nearest is None:
        return None
    paths = {nearest[-1]: nearest}
    for x in entries:
        if x not in paths:
            got = from_source(lambda s: s == x)
            if got is not None:
                paths[x] = got
    for x, path in paths.items():
        cycle = shortest_accepting_cycle(x, inside, inside_succ or succ, mask_of, full)
        if cycle is not None and (best is None or len(path) - 1 + len(cycle) < len(best[0]) - 1 + len(best[1])):
            best = (path, cycle)
    return best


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


def closure(start: Iterable[S], succ: Successors[S]) -> set[S]:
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
