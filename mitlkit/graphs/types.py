"""The shapes of the graphs the toolbox reads: states and (weighted) successor functions."""
from __future__ import annotations

from typing import Callable, Hashable, Iterable

State = Hashable
Successors = Callable[[State], Iterable[State]]
WeightedSuccessors = Callable[[State], Iterable[tuple[State, int]]]
