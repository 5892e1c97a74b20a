"""The shapes of the graphs the toolbox reads: states and (weighted) successor functions, generic in
the state type `S` (a callback over ints is then accepted where the states are ints)."""
from __future__ import annotations

from typing import Callable, Hashable, Iterable, TypeVar

State = Hashable
S = TypeVar("S", bound=Hashable)
Successors = Callable[[S], Iterable[S]]
WeightedSuccessors = Callable[[S], Iterable[tuple[S, int]]]
