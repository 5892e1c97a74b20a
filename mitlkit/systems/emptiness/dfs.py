"""The dfs engine: Couvreur's on-the-fly SCC search over the product's integer codes, then the
prefix and the accepting cycle of the lasso chosen by the strategy."""
from __future__ import annotations

from typing import Callable

from ...errors import InternalCheckError, SearchBudgetExceeded
from ...graphs import SCCSearch, accepting_cycle, couvreur_search, shortest_path
from ..product import BuchiWTS
from .recorder import SearchRecorder

CHECK_EVERY = 4096  # states between progress / memory-budget checks


def dfs_search(product: BuchiWTS, strategy: str, initial: list[int], succ: Callable[[int], list[int]],
               wsucc: Callable[[int], list[tuple[int, int]]], allowed: Callable[[int], bool],
               rec: SearchRecorder) -> tuple[tuple[list[int], list[int]] | None, bool]:
    """((prefix codes, cycle codes) of an accepting lasso or None, complete); the counts are in `rec`.

    "first" stops at the first accepting SCC (prefix = the DFS path to its root, cycle = shortest
    legs inside the SCC); "fewest_steps" / "least_time" explore everything, then take a
    breadth-first / Dijkstra prefix to the nearest state of an accepting SCC and from there the
    cycle by the same legs.

    Raises:
        SearchBudgetExceeded, MemoryBudgetExceeded: with the statistics so far.
    """
    mask_of = product.mask_function()
    full = product.full_mask

    def progress(found: SCCSearch) -> None:
        rec.tick(found.states, found.transitions)

    try:
        found = couvreur_search(initial, succ, mask_of, full, stop_first=strategy == "first",
                                max_states=rec.max_states, on_progress=progress, every=CHECK_EVERY)
    except SearchBudgetExceeded as e:
        rec.take(e.stats)
        raise rec.over_budget() from None
    rec.states, rec.transitions = found.states, found.transitions
    rec.depths[:] = found.depth_counts
    if strategy == "first":
        if found.path is None:
            return None, True
        root = found.path[-1]
        assert found.scc is not None, "a path to an accepting SCC comes with the SCC"
        cyc = accepting_cycle(root, found.scc.__contains__, wsucc, mask_of, full, weighted=False)
        return (found.path[:-1], cyc), False
    acc = found.accepting
    if not acc:
        return None, True
    weighted = strategy == "least_time"
    best = None
    for c0 in initial:  # the nearest accepting-SCC state over all initial states
        p = shortest_path(c0, acc.__contains__, wsucc, allowed, weighted, min_one=False)
        if p is not None:
            cost = len(p) if not weighted else path_cost(product, p)
            if best is None or cost < best[0]:
                best = (cost, p)
    if best is None:  # pragma: no cover - accepting SCCs are reachable by construction
        raise InternalCheckError("accepting SCC not reachable from an initial state")
    p = best[1]
    x = p[-1]
    sid = acc[x]
    cyc = accepting_cycle(x, lambda c: acc.get(c) == sid, wsucc, mask_of, full, weighted)
    return (p[:-1], cyc), True


def path_cost(product: BuchiWTS, path: list[int]) -> int:
    """The scaled duration of a path of product codes (lightest transition per step)."""
    return sum(min(w for _, w in product.steps(a, b)) for a, b in zip(path, path[1:]))
