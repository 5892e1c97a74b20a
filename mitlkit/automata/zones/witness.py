"""Concrete lasso timed words from accepting lassos of the zone graph (docs/satisfiability.md).

A lasso of the zone graph is a sequence of positions: a prefix of m steps and a cycle of L
steps, each step one edge per component. The word repeats the cycle forever with one period P:
position i of the cycle's k-th iteration is at τ_i + kP. Its timestamps are unknowns T_0 = 0,
T_1, … T_{m+L−1}; for a fixed P, every clock value the edges read is a difference of two of them
(shifted by P when the clock was last reset in the previous iteration), so the guards, the
strictly increasing times and the wrap-around are difference constraints: one DBM over the
timestamps, whose rational point (`dbm.a_point`) is the word. The second iteration stands for
all later ones: a clock reset in the cycle reads the same values from then on, and a clock never
reset in the cycle only grows, so only its lower bounds may be read there (an upper bound makes
the candidate infeasible).

P is not known in advance: a linear program over the timestamps and P (maximizing the slack of
the strict constraints) proposes one, and a few simple fractions near it and a few round values
are tried exactly, for the cycle and for it unrolled two and three times (each iteration of an
unrolled cycle may then take other delays). The letters
are the positive propositions of the edges taken. The caller re-checks the word against the
reference semantics; `lasso_word` only proposes it.
"""
from __future__ import annotations

from fractions import Fraction
from typing import Iterator, Sequence

import numpy as np

from ...logic.words import LassoWord
from . import dbm
from .graph import Step

__all__ = ["lasso_word", "UNROLLINGS"]

#: how many times the cycle is unrolled at most when looking for a periodic word
UNROLLINGS = 3
#: candidate periods are multiples of 1/(2·PARTS·scale)
PARTS = 8


def lasso_word(steps: Sequence[Step], loop_start: int, scale: int, ap: frozenset[str]) -> LassoWord | None:
    """A lasso timed word whose positions take `steps` (the cycle from `loop_start` on repeated
    forever), with rational timestamps, or None when no tried period fits (module docstring).
    `scale` is the zone graph's time scale (guard constants are multiples of 1/scale)."""
    prefix, cycle = list(steps[:loop_start]), list(steps[loop_start:])
    for unroll in range(1, UNROLLINGS + 1):
        word = _periodic(prefix, cycle * unroll, scale, ap)
        if word is not None:
            return word
    return None


def _periodic(prefix: list[Step], cycle: list[Step], scale: int, ap: frozenset[str]) -> LassoWord | None:
    m = len(prefix)
    seq = prefix + cycle
    rows = _constraints(seq, m)
    if rows is None:
        return None
    den = scale * 2 * PARTS  # candidate periods are multiples of 1/den
    for period in _candidates(rows, len(seq), den):
        d = _system(rows, len(seq), period, den)
        if d is None:
            continue
        point = dbm.a_point(d, den)
        if point is None:  # pragma: no cover - a canonical non-empty DBM has a point
            continue
        times = [Fraction(0)] + point
        entries = [(times[i], _letter(s, ap)) for i, s in enumerate(seq)]
        return LassoWord(tuple(entries[:m]), tuple(entries[m:]), Fraction(period, den))
    return None


def _letter(step: Step, ap: frozenset[str]) -> frozenset[str]:
    return frozenset().union(*(e.positive & ap for e in step.edges))


Row = tuple[int, int, int, str, Fraction]
#: a row `lhs op c` as (sign, strict) parts `sign·lhs ≤ sign·c` (strict: `<`)
_SIDES = {"<": ((1, True),), "<=": ((1, False),), ">": ((-1, True),), ">=": ((-1, False),),
          "==": ((1, False), (-1, False))}


def _constraints(seq: list[Step], m: int) -> list[Row] | None:
    """The word's constraints as rows (i, r, k, op, c): T_i − T_r + k·P op c (module docstring);
    None when no period can work (an upper bound on a clock the cycle never resets)."""
    n = len(seq)
    rows: list[Row] = [(i, i - 1, 0, ">", Fraction(0)) for i in range(1, n)]
    rows.append((m, n - 1, 1, ">", Fraction(0)))  # the next iteration starts after the cycle's last position
    cycle_resets: dict[str, list[int]] = {}
    for i in range(m, n):
        for e in seq[i].edges:
            for x in e.resets:
                cycle_resets.setdefault(x, []).append(i)
    last: dict[str, int] = {}  # clock -> position of its last reset so far (first iteration)
    for i, s in enumerate(seq):
        for e in s.edges:
            for g in e.constraints:
                r = last.get(g.clock, 0)
                rows.append((i, r, 0, g.op, g.bound))
                if i < m:
                    continue
                resets = cycle_resets.get(g.clock, [])  # the second iteration, and every later one
                before = [p for p in resets if p < i]
                if before:
                    rows.append((i, max(before), 0, g.op, g.bound))
                elif resets:
                    rows.append((i, max(resets), 1, g.op, g.bound))
                elif g.op in (">", ">="):
                    rows.append((i, r, 1, g.op, g.bound))
                else:
                    return None
        for e in s.edges:
            for x in e.resets:
                last[x] = i
    return rows


def _candidates(rows: list[Row], n: int, den: int) -> Iterator[int]:
    """Periods to try, in 1/den: whole time units up to twice the largest constant (at most 16),
    then simple fractions near the most central
    period of the rows' relaxation (a linear program maximizing the slack of the strict rows,
    scipy's HiGHS: imported only when the round values fail)."""
    largest = max((c for *_, c in rows), default=Fraction(0))
    rounds = [den * k for k in range(1, min(int(2 * largest) + 2, 16) + 1)]
    yield from rounds
    from scipy.optimize import linprog

    nv = n + 1  # T_1..T_{n-1}, P, slack
    a, b = [], []
    for i, r, k, op, c in rows:
        for sign, strict in _SIDES[op]:
            row = [0.0] * nv
            if i:
                row[i - 1] += sign
            if r:
                row[r - 1] -= sign
            row[n - 1] += sign * k
            row[n] = 1.0 if strict else 0.0
            a.append(row)
            b.append(float(sign * c))
    cost = [0.0] * nv
    cost[n] = -1.0
    bounds = [(0, None)] * n + [(0, 1)]
    res = linprog(cost, A_ub=a or None, b_ub=b or None, bounds=bounds, method="highs")
    if res.status == 0 and res.x[n] > 1e-9:
        p = Fraction(float(res.x[n - 1]))
        near = [int(p.limit_denominator(limit) * den) for limit in (1, 2, 4, 8, 16, den)] + [int(round(p * den))]
        yield from (q for q in dict.fromkeys(near) if q > 0 and q not in rounds)


def _system(rows: list[Row], n: int, period: int, den: int) -> np.ndarray | None:
    """The canonical DBM over T_1..T_{n-1} (T_0 = 0 the reference) of `rows` for the period
    `period` (in 1/den), or None when infeasible."""
    d = dbm.universe(n - 1)
    for i, r, k, op, c in rows:
        scaled = c * den
        if scaled.denominator != 1:  # pragma: no cover - den is a multiple of the constants' denominators
            raise ValueError(f"constant {c} is not a multiple of 1/{den}")
        bound = int(scaled) - k * period
        if i == r:
            if not {"<": 0 < bound, "<=": 0 <= bound, ">": 0 > bound, ">=": 0 >= bound, "==": bound == 0}[op]:
                return None
            continue
        if op in ("<", "<=", "==") and not dbm.constrain(d, i, r, dbm.bound(bound, op == "<")):
            return None
        if op in (">", ">=", "==") and not dbm.constrain(d, r, i, dbm.bound(-bound, op == ">")):
            return None
    return d
