"""Couvreur's iterative on-the-fly generalized-Büchi SCC search (`couvreur_search`)."""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Iterable

from ..errors import SearchBudgetExceeded
from .types import S, Subsumption, Successors


@dataclass
class SCCSearch:
    """What `couvreur_search` found and how much it looked at.

    With `stop_first`: `path` (the DFS stack from an initial state to the root of the first
    accepting SCC, the root last) and `scc` (the states of that candidate SCC seen so far: all in
    one SCC that meets every acceptance set) or both None when there is none; `stored` then has
    every state stored as a key (to shorten the lasso within them, `paths.shortest_lasso`). Without: `accepting`
    maps every state of every accepting SCC to the SCC's number (1, 2, ...). `states` counts the
    states stored, `transitions` the successors generated (drawn from the successor iterables,
    which may be lazy), `depth_counts[d]` the states first reached at DFS depth d, `covered` the
    new states not stored because a `Subsumption` covered them.
    """

    path: list | None = None
    scc: set | None = None
    stored: dict = field(default_factory=dict)
    accepting: dict = field(default_factory=dict)
    states: int = 0
    transitions: int = 0
    depth_counts: list[int] = field(default_factory=list)
    covered: int = 0

    def counts(self) -> dict:
        """The statistics as a plain mapping (the `stats` of a budget exception)."""
        return {"states": self.states, "transitions": self.transitions, "covered": self.covered,
                "depth_counts": list(self.depth_counts)}


def couvreur_search(initial: Iterable[S], succ: Successors[S], mask_of: Callable[[S], int], full: int, *,
                    stop_first: bool, max_states: int | None = None,
                    on_progress: Callable[[SCCSearch], None] | None = None, every: int = 4096,
                    subsumption: Subsumption | None = None) -> SCCSearch:
    """Couvreur's (1999) iterative on-the-fly generalized-Büchi SCC search.

    Each candidate-SCC root carries the union of its states' masks plus a "has a cycle" bit, set
    when an edge closes a cycle inside the candidate; a candidate whose mask is complete is a
    non-trivial SCC meeting every acceptance set, i.e. it holds an accepting lasso. With
    `stop_first` the search stops there; otherwise it explores everything reachable and records
    the states of every accepting SCC. `on_progress(result)` is called every `every` new states
    (progress bars, memory budgets; it may raise to stop the search).

    With a `subsumption` (only with `stop_first`) every state of a completed SCC is retired, and a
    new state it covers is not stored but treated as a retired one. That keeps the verdict exact:
    with `stop_first` a completed SCC has no accepting cycle, and by induction on the order of
    completion no accepting path leaves it either (each leads to a state completed earlier, or
    covered by one, whose runs are a retired state's), so no accepting run starts at a retired or
    covered state; cycles are only ever closed through stored states.

    Raises:
        SearchBudgetExceeded: more than `max_states` states would be stored (its `stats` is
            `SCCSearch.counts()` at that moment, `limit` is `max_states`).
    """
    if subsumption is not None and not stop_first:
        raise ValueError("subsumption by retired states needs stop_first: a completed SCC may reach an accepting one")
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
        todo_i.append(iter(succ(init)))
        if not depths:
            depths.append(0)
        depths[0] += 1
        while todo_i:
            for t in todo_i[-1]:  # resumes where this state's successor iterator stopped (lazily)
                trans += 1
                h = H.get(t)
                if h is None:
                    if subsumption is not None and subsumption.covered(t):
                        out.covered += 1
                        continue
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
                    todo_i.append(iter(succ(t)))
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
                        out.path, out.scc, out.stored = path[:start + 1], set(active[k:]), H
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
                        if subsumption is not None:
                            subsumption.retire(x)
                        if good:
                            accepting[x] = n_acc
                        if x == c:
                            break
    out.states, out.transitions = count, trans
    return out
