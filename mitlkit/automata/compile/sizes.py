"""Sizes that follow from a formula's constants, known before any exploration (docs/compiler.md §12).

A component of `φ1 U_I φ2` keeps up to K = 2⌈l/(u−l)⌉ + 1 groups and `φ1 R_I φ2` up to ⌈u/(u−l)⌉
windows, whatever the rest of the formula: with I = [10^6, 10^6 + 1] that is two million groups.
But K counts obligations pending *at once*, and a subformula whose obligation is raised at most once
in any run needs one group: `F[10^6, 10^6+1] p` alone needs one clock. `raised_once` finds those
subformulas; `check_groups` refuses, before any work, a component whose group count alone exceeds
the location budget (its automaton has a location per number of pending groups).
"""
from __future__ import annotations

from typing import Iterable

from ...errors import CompileBudgetExceeded
from ...logic.ast import Formula, Next, Release, Temporal, Until
from ..components import Component
from .normal import maximal_temporal

__all__ = ["raised_once", "check_groups"]


def _once_argument(g: Temporal) -> int:
    """The index among `g.children()` of the argument `g` demands at most once per obligation:
    X's argument, U's φ2 (one witness), R's φ1 (one release); U's φ1 and R's φ2 are demanded at
    every position of a window."""
    if isinstance(g, Until):
        return 1
    if isinstance(g, (Next, Release)):
        return 0
    raise TypeError(f"not in negation normal form: {type(g).__name__}")  # pragma: no cover


def raised_once(temporal: Iterable[Temporal]) -> set[Formula]:
    """The temporal subformulas (of an NNF formula, given parents before children) whose obligation
    is raised at most once in any run: those raised only at position 0 (no temporal parent), or
    only through arguments demanded once by parents that are themselves raised once."""
    temporal = list(temporal)
    raisers: dict[Formula, list[tuple[Formula, bool]]] = {g: [] for g in temporal}
    for g in temporal:
        once_index = _once_argument(g)
        for index, c in enumerate(g.children()):
            for h in maximal_temporal(c):
                raisers[h].append((g, index == once_index))
    once: set[Formula] = set()
    for g in temporal:  # parents first: a raiser's verdict is known before its children's
        if all(ok and parent in once for parent, ok in raisers[g]):
            once.add(g)
    return once


def check_groups(components: Iterable[Component], max_locations: int) -> None:
    """Raise `CompileBudgetExceeded` when a component's group count exceeds the location budget.

    A component with K groups reaches a location per number of pending groups 0..K, so K + 1 >
    `max_locations` means the budget would be spent; this is known from the constants alone."""
    for comp in components:
        k = getattr(comp, "K", 1)
        if k + 1 > max_locations and isinstance(comp.node, Temporal):   # K > 1: an Until or a Release
            iv = comp.node.interval
            what = "groups of pending obligations, 2⌈l/(u−l)⌉ + 1" if isinstance(comp.node, Until) \
                else "windows of pending obligations, ⌈u/(u−l)⌉"
            raise CompileBudgetExceeded(
                f"{comp.node} needs {k} {what} with interval {iv} (one location per number pending): more "
                f"than the budget of {max_locations} locations; a wider interval (relative to its lower "
                f"bound) needs fewer",
                {"groups": k}, limit=max_locations)
