"""The on-the-fly explorations with a state budget: breadth-first numbering (`BreadthFirst`, for every
search that numbers the states it reaches) and a depth-first path to a target (`depth_first_path`).

`BreadthFirst(initial, max_states=..., exceeded=...)` numbers states 0, 1, 2, ... in breadth-first
order, the initial states first (duplicates once). Iterating it yields `(id, state)` in that
order, including the states numbered while iterating (`id(target)` numbers a new target), so a
caller's loop is the classical queue-driven breadth-first search and records its own edges,
statistics and memory checks. A new state beyond `max_states` numbered states raises the
exception `exceeded(count)` builds (a `mitlkit.errors.BudgetExceeded` subclass with the caller's
statistics; by default a `SearchBudgetExceeded` with {"states": count}): the budget is checked before the state is numbered, the initial states are never
refused.

Examples:
    >>> succ = {"a": ["b", "c"], "b": ["c", "a"], "c": ["d"], "d": []}
    >>> bfs = BreadthFirst(["a", "a"])
    >>> edges = [(i, bfs.id(t)) for i, s in bfs for t in succ[s]]
    >>> bfs.states, edges
    (['a', 'b', 'c', 'd'], [(0, 1), (0, 2), (1, 2), (1, 0), (2, 3)])
    >>> small = BreadthFirst(["a"], max_states=2, exceeded=lambda n: OverflowError(f"more than {n} states"))
    >>> [small.id(t) for _, s in small for t in succ[s]]
    Traceback (most recent call last):
    ...
    OverflowError: more than 2 states
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Generic, Hashable, Iterable, Iterator, TypeVar

from mitlkit.errors import SearchBudgetExceeded

S = TypeVar("S", bound=Hashable)

__all__ = ["BreadthFirst", "PathSearch", "depth_first_path"]


class BreadthFirst(Generic[S]):
    """States numbered in breadth-first order from `initial`, at most `max_states` of them."""

    def __init__(self, initial: Iterable[S], *, max_states: int | None = None,
                 exceeded: Callable[[int], BaseException] | None = None):
        self.max_states = max_states
        self.exceeded = exceeded or (lambda n: SearchBudgetExceeded(f"more than {max_states} states",
                                                                    {"states": n}, limit=max_states))
        self.states: list[S] = []
        self.ids: dict[S, int] = {}
        for s in initial:
            if s not in self.ids:
                self.ids[s] = len(self.states)
                self.states.append(s)

    def id(self, state: S) -> int:
        """The number of `state`, numbering it (last in the queue) if it is new."""
        i = self.ids.get(state)
        if i is None:
            if self.max_states is not None and len(self.states) >= self.max_states:
                raise self.exceeded(len(self.states))
            i = self.ids[state] = len(self.states)
            self.states.append(state)
        return i

    def __iter__(self) -> Iterator[tuple[int, S]]:
        """`(id, state)` in breadth-first order, until no state is left to visit."""
        k = 0
        while k < len(self.states):
            yield k, self.states[k]
            k += 1

    def __len__(self) -> int:
        return len(self.states)


@dataclass
class PathSearch:
    """What `depth_first_path` found: `path` (initial state first, the target last) or None, the
    `states` it stored and the `transitions` it drew from the successor iterables."""

    path: list | None = None
    states: int = 0
    transitions: int = 0

    def counts(self) -> dict:
        """The statistics as a plain mapping (the `stats` of a budget exception)."""
        return {"states": self.states, "transitions": self.transitions}


def depth_first_path(initial: Iterable[S], succ: Callable[[S], Iterable[S]], is_target: Callable[[S], bool], *,
                     max_states: int | None = None, on_progress: Callable[[PathSearch], None] | None = None,
                     every: int = 4096) -> PathSearch:
    """The depth-first stack from an initial state to the first target the search meets, each state
    stored once and its successors drawn lazily (so a first path ends the search early); no path:
    `path` None after everything reachable was stored. `on_progress(result)` is called every `every`
    new states (progress bars, memory budgets; it may raise to stop the search).

    Raises:
        SearchBudgetExceeded: more than `max_states` states would be stored (its `stats` is
            `PathSearch.counts()`, `limit` is `max_states`); the initial states are never refused.

    Examples:
        >>> succ = {0: [1, 2], 1: [3], 2: [4], 3: [], 4: []}
        >>> found = depth_first_path([0], succ.__getitem__, lambda s: s == 4)
        >>> found.path, found.states, found.transitions
        ([0, 2, 4], 5, 4)
        >>> depth_first_path([0], succ.__getitem__, lambda s: s == 9).path is None
        True
    """
    out = PathSearch()
    seen: set[S] = set()
    tick = max(1, every)
    for s0 in initial:
        if s0 in seen:
            continue
        seen.add(s0)
        stack = [(s0, iter(succ(s0)))]
        while stack:
            s, it = stack[-1]
            if is_target(s):
                out.path, out.states = [x for x, _ in stack], len(seen)
                return out
            for nxt in it:   # resumes where this state's successor iterator stopped (lazily)
                out.transitions += 1
                if nxt not in seen:
                    break
            else:
                stack.pop()
                continue
            seen.add(nxt)
            out.states = len(seen)
            if max_states is not None and out.states > max_states:
                out.states -= 1
                raise SearchBudgetExceeded(f"more than {max_states} states", out.counts(), limit=max_states)
            if on_progress is not None and not out.states % tick:
                on_progress(out)
            stack.append((nxt, iter(succ(nxt))))
    out.states = len(seen)
    return out
