"""The zones of retired states, by locations: inclusion-based pruning that keeps Büchi emptiness exact.

`couvreur_search` retires every state whose SCC completed without an accepting cycle; no accepting
run starts there (`mitlkit.graphs.search`). A new state whose zone is included in a retired zone
of the same component locations has no accepting run either: every valuation of its zone is one
of the retired zone, with the same locations, so every run from it is a run from the retired
state (the tick flag only marks the state itself, and a run's acceptance is about infinitely many
states). Such a state is never stored (docs/satisfiability.md, "Subsumption").
"""
from __future__ import annotations

import numpy as np

from .graph import State

__all__ = ["RetiredZones"]


class RetiredZones:
    """`covered(state)`: is the state's zone included in a retired zone of its locations;
    `retire(state)`: remember a retired state's zone. Zones are compared as flat int64 rows of
    their canonical DBMs (inclusion is entry-wise), many rows at once."""

    _BATCH = 16

    def __init__(self) -> None:
        self._stacks: dict[tuple[int, ...], np.ndarray] = {}
        self._pending: dict[tuple[int, ...], list[np.ndarray]] = {}

    def covered(self, state: State) -> bool:
        locs, _, zone = state
        z = np.frombuffer(zone, dtype=np.int64)
        pending = self._pending.get(locs)
        if pending:
            if len(pending) >= self._BATCH:
                rows = [self._stacks[locs]] if locs in self._stacks else []
                self._stacks[locs] = np.vstack(rows + pending)
                pending.clear()
            elif any(bool((z <= row).all()) for row in pending):
                return True
        stack = self._stacks.get(locs)
        return stack is not None and bool((z <= stack).all(axis=1).any())

    def retire(self, state: State) -> None:
        locs, _, zone = state
        self._pending.setdefault(locs, []).append(np.frombuffer(zone, dtype=np.int64))
