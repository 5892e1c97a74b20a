"""The work budget of one compilation: locations, seconds and resident memory.

`Effort.tick(stats)` is called once per explored state; it reads the clock, and every `EVERY`
ticks, when a `MemoryBudget` is given, the resident memory (reductions call `check` per pass). Past a budget it
raises the matching `BudgetExceeded` (exit 2), never returning a partial automaton.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field

from ...budget import MemoryBudget
from ...errors import CompileTimeExceeded

__all__ = ["Effort"]

EVERY = 512


@dataclass
class Effort:
    """Budgets of one compilation: `max_locations` explored, `max_seconds` of wall time (None: no
    limit), `memory` (None: no limit); `what` names the formula in messages."""

    max_locations: int
    max_seconds: float | None = None
    memory: MemoryBudget | None = None
    what: str = ""
    hint: str = ""
    _start: float = field(default_factory=time.perf_counter)
    _ticks: int = 0

    def __post_init__(self) -> None:
        if len(self.what) > 100:  # messages stay one readable line
            self.what = self.what[:97] + "..."

    def tick(self, stats: dict | None = None) -> None:
        """Count one unit of work; check the clock every unit (cheap) and memory every `EVERY`."""
        self._ticks += 1
        if self._ticks % EVERY == 0:
            self.check(stats)
        elif self.max_seconds is not None and time.perf_counter() - self._start > self.max_seconds:
            self.check(stats)

    def check(self, stats: dict | None = None) -> None:
        """Raise when the time or memory budget is spent."""
        if self.max_seconds is not None:
            spent = time.perf_counter() - self._start
            if spent > self.max_seconds:
                raise CompileTimeExceeded(
                    f"compiling {self.what} took more than the budget of {self.max_seconds:g} s{self.hint}",
                    dict(stats or {}, seconds=round(spent, 3)), limit=self.max_seconds)
        if self.memory is not None:
            self.memory.check(f"compiling {self.what}", stats or {})
