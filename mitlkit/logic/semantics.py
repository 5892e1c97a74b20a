"""The reference point-wise semantics of MITL on lasso timed words: the oracle for everything else.

Straight from the paper's definition (non-strict future: `φ1 U_I φ2` at i needs j ≥ i with
τ(j)−τ(i) ∈ I, φ2 at j, φ1 on i ≤ k < j). Exact rationals throughout.

A lasso word's suffixes from positions m+q·k+r (q ≥ 0) are all the same timed word up to a time
shift, and MITL is invariant under time shifts, so each subformula's truth is a vector over the
m+k canonical positions. A U-scan stops when the interval is passed, when φ1 fails, or—for
intervals unbounded above—once the lower bound holds and a whole loop iteration has been seen.
"""
from __future__ import annotations

from .ast import (
    Always, And, Atom, Const, Eventually, Formula, Iff, Implies, Interval, Next, Not, Or, Release, Until,
)
from ..errors import InputError
from .words import LassoWord

Vector = tuple[bool, ...]


def _until(word: LassoWord, interval: Interval, left: Vector, right: Vector) -> Vector:
    m, k = len(word.prefix), len(word.loop)
    out = []
    for i in range(m + k):
        ti = word.time(i)
        holds = False
        j = i
        settled_from = None  # first j (in the loop part) from which the time constraint holds forever
        while True:
            d = word.time(j) - ti
            if interval.above(d):
                break
            c = word.canonical(j)
            if interval.contains(d) and right[c]:
                holds = True
                break
            if not left[c]:
                break
            if not interval.bounded and not interval.below(d) and j >= m:
                if settled_from is None:
                    settled_from = j
                elif j - settled_from + 1 >= k:
                    break
            j += 1
        out.append(holds)
    return tuple(out)


def _next(word: LassoWord, interval: Interval, arg: Vector) -> Vector:
    m, k = len(word.prefix), len(word.loop)
    return tuple(
        interval.contains(word.time(i + 1) - word.time(i)) and arg[word.canonical(i + 1)] for i in range(m + k)
    )


def truth_vector(formula: Formula, word: LassoWord) -> Vector:
    """Truth of `formula` at each canonical position 0..len(prefix)+len(loop)-1 of `word`."""
    memo: dict[Formula, Vector] = {}
    for f in formula.subformulas():
        if f in memo:
            continue
        n = len(word.prefix) + len(word.loop)
        if isinstance(f, Const):
            v = (f.value,) * n
        elif isinstance(f, Atom):
            v = tuple(f.name in word.letter(i) for i in range(n))
        elif isinstance(f, Not):
            v = tuple(not x for x in memo[f.arg])
        elif isinstance(f, And):
            v = tuple(a and b for a, b in zip(memo[f.left], memo[f.right]))
        elif isinstance(f, Or):
            v = tuple(a or b for a, b in zip(memo[f.left], memo[f.right]))
        elif isinstance(f, Implies):
            v = tuple((not a) or b for a, b in zip(memo[f.left], memo[f.right]))
        elif isinstance(f, Iff):
            v = tuple(a == b for a, b in zip(memo[f.left], memo[f.right]))
        elif isinstance(f, Next):
            v = _next(word, f.interval, memo[f.arg])
        elif isinstance(f, Eventually):
            v = _until(word, f.interval, (True,) * n, memo[f.arg])
        elif isinstance(f, Always):
            neg = tuple(not x for x in memo[f.arg])
            v = tuple(not x for x in _until(word, f.interval, (True,) * n, neg))
        elif isinstance(f, Until):
            v = _until(word, f.interval, memo[f.left], memo[f.right])
        elif isinstance(f, Release):
            nl = tuple(not x for x in memo[f.left])
            nr = tuple(not x for x in memo[f.right])
            v = tuple(not x for x in _until(word, f.interval, nl, nr))
        else:  # pragma: no cover - every Formula subclass is handled above
            raise TypeError(f"unknown formula node {type(f).__name__}")
        memo[f] = v
    return memo[formula]


def evaluate(formula: Formula, word: LassoWord, position: int = 0) -> bool:
    """Whether `(word, position) ⊨ formula` under the point-wise semantics."""
    if isinstance(position, bool) or not isinstance(position, int) or position < 0:
        raise InputError("position", f"expected a non-negative integer, got {position!r}")
    return truth_vector(formula, word)[word.canonical(position)]
