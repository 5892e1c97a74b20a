"""Clock bounds of the compiler: one interval per clock, on integers (docs/compiler.md §1).

Constants are integers (the formula's constants times the LCM of their denominators). A clock's
bounds are two integers: lo2 = 2b for `>= b`, 2b+1 for `> b`; hi2 = 2b for `<= b`, 2b−1 for `< b`.
The interval is empty iff lo2 > hi2; a tighter bound is a larger lo2 or a smaller hi2. A `Bounds`
value is the conjunction of such intervals, sorted by clock, trivial ones left out: equal
conjunctions are equal tuples, so edges can be compared and hashed by their guards.
"""
from __future__ import annotations

import math
from typing import Iterable, Iterator

__all__ = ["INF", "Bounds", "merge", "merge_bounds", "as_constraints", "weaker", "holds_at_zero"]

INF = math.inf  # no upper bound; unlike a large integer it cannot collide with a real one
Bounds = tuple[tuple[str, int, float], ...]  # sorted (clock, lo2, hi2: an int or INF), trivial bounds left out


def _code(op: str, b: int) -> tuple[int, float]:
    return {">=": (2 * b, INF), ">": (2 * b + 1, INF), "<=": (0, 2 * b), "<": (0, 2 * b - 1),
            "==": (2 * b, 2 * b)}[op]


def merge(bounds: Bounds, constraints: Iterable[tuple[str, str, int]]) -> Bounds | None:
    """`bounds` tightened by `constraints` (clock, op, bound); None if some clock's interval is empty."""
    d: dict[str, tuple[int, float]] = {c: (lo, hi) for c, lo, hi in bounds}
    for clock, op, b in constraints:
        lo, hi = d.get(clock, (0, INF))
        clo, chi = _code(op, b)
        lo, hi = max(lo, clo), min(hi, chi)
        if lo > hi:
            return None
        d[clock] = (lo, hi)
    return tuple(sorted((c, lo, hi) for c, (lo, hi) in d.items() if (lo, hi) != (0, INF)))


def merge_bounds(a: Bounds, b: Bounds) -> Bounds | None:
    """The conjunction of two bounds (sorted by clock); None if it is empty."""
    if not a:
        return b
    if not b:
        return a
    out = []
    i = j = 0
    na, nb = len(a), len(b)
    while i < na and j < nb:
        x, y = a[i], b[j]
        if x[0] == y[0]:
            lo, hi = max(x[1], y[1]), min(x[2], y[2])
            if lo > hi:
                return None
            out.append((x[0], lo, hi))
            i += 1
            j += 1
        elif x[0] < y[0]:
            out.append(x)
            i += 1
        else:
            out.append(y)
            j += 1
    out.extend(a[i:])
    out.extend(b[j:])
    return tuple(out)


def as_constraints(bounds: Bounds) -> Iterator[tuple[str, str, int]]:
    """(clock, op, bound) triples equivalent to `bounds`."""
    for c, lo, hi in bounds:
        if lo == hi and lo % 2 == 0:
            yield (c, "==", lo // 2)
            continue
        if lo > 0:
            yield (c, ">" if lo % 2 else ">=", lo // 2)
        if hi < INF:
            yield (c, "<" if hi % 2 else "<=", int((hi + 1) // 2))  # hi is an int below INF


def weaker(a: Bounds, b: Bounds) -> bool:
    """Whether every valuation satisfying `b` satisfies `a`."""
    if not a:
        return True
    db = {c: (lo, hi) for c, lo, hi in b}
    for c, lo, hi in a:
        blo, bhi = db.get(c, (0, INF))
        if blo < lo or bhi > hi:
            return False
    return True


def holds_at_zero(bounds: Bounds) -> bool:
    """Whether the valuation with every clock 0 satisfies `bounds`."""
    return all(lo == 0 for _, lo, _ in bounds)
