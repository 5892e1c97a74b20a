"""The zones of retired states, by locations: inclusion-based pruning that keeps Büchi emptiness exact.

`couvreur_search` retires every state whose SCC completed without an accepting cycle; no accepting
run starts there (`mitlkit.graphs.search`). A new state whose zone is included in a retired zone
of the same component locations has no accepting run either: every valuation of its zone is one
of the retired zone, with the same locations, so every run from it is a run from the retired
state (the tick flag only marks the state itself, and a run's acceptance is about infinitely many
states). Such a state is never stored (docs/satisfiability.md, "Subsumption"). The zone graph asks
the same of a successor's zone before extrapolating it (`ZoneGraph.pruning`): the concrete
successors lie in that smaller zone, so the argument holds for it too, and the extrapolation is saved.
"""
from __future__ import annotations

from typing import Any

import numpy as np

__all__ = ["RetiredZones"]


class RetiredZones:
    """`covered(state)`: is the state's zone included in a retired zone of its locations;
    `retire(state)`: remember a retired state's zone. Zones are compared as flat int64 rows of
    their canonical DBMs (inclusion is entry-wise), many rows at once; `hits` counts the zones
    found included."""

    _BATCH = 16

    def __init__(self) -> None:
        self._stacks: dict[tuple[int, ...], np.ndarray] = {}
        self._pending: dict[tuple[int, ...], list[np.ndarray]] = {}
        self.hits = 0

    def covered(self, state: Any) -> bool:
        locs, _, zone = state
        return self.includes(locs, np.frombuffer(zone, dtype=np.int64))

    def includes(self, locs: tuple[int, ...], z: np.ndarray) -> bool:
        """Whether the canonical non-empty zone `z` (flat) is included in a retired zone of `locs`."""
        if self._included(locs, z):
            self.hits += 1
            return True
        return False

    def _included(self, locs: tuple[int, ...], z: np.ndarray) -> bool:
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

    def retire(self, state: Any) -> None:
        locs, _, zone = state
        self._pending.setdefault(locs, []).append(np.frombuffer(zone, dtype=np.int64))
