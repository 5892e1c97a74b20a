"""One breadth-first exploration with a state budget, for every search that numbers the states it reaches.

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

from typing import Callable, Generic, Hashable, Iterable, Iterator, TypeVar

from mitlkit.errors import SearchBudgetExceeded

S = TypeVar("S", bound=Hashable)

__all__ = ["BreadthFirst"]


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
