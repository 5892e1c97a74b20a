"""The reference point-wise semantics of MITL on lasso timed words: the oracle for everything else.

Straight from the paper's definition (non-strict future: `φ1 U_I φ2` at i needs j ≥ i with
τ(j)−τ(i) ∈ I, φ2 at j, φ1 on i ≤ k < j). Exact rationals (`Fraction`) throughout, no recursion.

A lasso word's suffixes from positions m+q·k+r (q ≥ 0) are all the same timed word up to a time
shift, and MITL is invariant under time shifts, so each subformula's truth is a vector over the
n = m+k canonical positions, computed bottom-up, one vector per distinct subformula.

`φ1 U_I φ2` is computed for all n positions in one left-to-right sweep over the canonical
positions and one more loop iteration (the "unrolling", n+k positions), in time linear in the
word's length whatever the bounds of I (plus one binary search over the loop for a position whose
bounded window reaches past the unrolling). The argument, in docs/logic.md (section *The reference
semantics*):

(A) if φ1 fails at some position ≥ i (i < n), it first fails inside the unrolling (the positions
    from i to the unrolling's end hold a whole loop iteration), so `fail[i]`, the first position
    ≥ i where φ1 fails, is read off a table built by one backward pass;
(B) τ increases, so the positions j with τ(j)−τ(i) ∈ I form a range whose two ends never move
    left as i grows: two pointers, each moving at most n+k times in total;
(C) a prefix count of φ2 tells in O(1) whether φ2 holds somewhere in a range of the unrolling;
(D) only if φ1 never fails after i can the answer lie past the unrolling; there only loop
    positions lie, and a time range there, moved back by whole iterations (times shift by the
    period, letters and truth repeat), falls inside the unrolling's two loop iterations — or, if
    longer than the period, contains a whole iteration.

Examples:
    >>> from mitlkit.logic.parser import parse
    >>> w = LassoWord(((0, {"a"}), (1, set())), ((2, {"goal"}),), 1)
    >>> [evaluate(parse(t), w) for t in ("F goal", "F[0,1] goal", "a U goal", "G[2,inf) goal")]
    [True, False, False, True]
"""
from __future__ import annotations

from bisect import bisect_left, bisect_right
from fractions import Fraction

from .ast import (
    Always, And, Atom, Const, Eventually, Formula, Iff, Implies, Interval, Next, Not, Or, Release, Until,
)
from ..errors import InputError
from .words import LassoWord

Vector = tuple[bool, ...]


def _first_not_below(times: list[Fraction], start: int, end: int, t: Fraction, closed: bool) -> int:
    """The first j in [start, end] with times[j] ≥ t (closed) or > t (open); `end` if none before it."""
    j = start
    if closed:
        while j < end and times[j] < t:
            j += 1
    else:
        while j < end and times[j] <= t:
            j += 1
    return j


def _until(word: LassoWord, interval: Interval, left: Vector, right: Vector) -> Vector:
    """Truth of `left U_interval right` at the canonical positions (the module doc's (A)–(D))."""
    m, k = len(word.prefix), len(word.loop)
    n = m + k
    size = n + k  # the unrolling: canonical positions 0..n-1, then one more loop iteration
    times = [word.time(j) for j in range(size)]  # times[m:size]: the loop's first two iterations
    canon = [j if j < n else j - k for j in range(size)]
    hits = [0] * (size + 1)  # (C) hits[j]: positions < j where `right` holds
    for j in range(size):
        hits[j + 1] = hits[j] + right[canon[j]]
    fail = [size] * (size + 1)  # (A) fail[j]: first position ≥ j where `left` fails, `size` if none
    for j in range(size - 1, -1, -1):
        fail[j] = j if not left[canon[j]] else fail[j + 1]
    loop_hit = hits[n] > hits[m]  # `right` holds somewhere in the loop
    a, b, lo_closed, hi_closed = interval.lo, interval.hi, interval.lo_closed, interval.hi_closed
    period, loop_start = word.shift, times[m]
    out = []
    lo = hi = 0  # (B) the window of i within the unrolling: positions lo..hi-1
    for i in range(n):
        ti = times[i]
        lo = _first_not_below(times, max(lo, i), size, ti + a, lo_closed)  # first j: τ(j)−τ(i) not below I
        hi = size if b is None else _first_not_below(times, max(hi, lo), size, ti + b, not hi_closed)  # ... above I
        last = min(hi - 1, fail[i])  # φ2 may hold where φ1 first fails, not after it
        if lo <= last and hits[last + 1] > hits[lo]:
            out.append(True)
        elif fail[i] < size or hi < size:  # φ1 fails, or the window ends, inside the unrolling
            out.append(False)
        elif b is None:  # (D) φ1 forever, I unbounded: φ2 at arbitrarily late loop positions or never
            out.append(loop_hit)
        else:  # (D) the positions past the unrolling with τ(j) in [x, y] (the window's rest)
            x, x_closed = (ti + a, lo_closed) if ti + a > times[-1] else (times[-1], False)
            y = ti + b
            if y - x > period:  # a range longer than the period holds a whole loop iteration
                out.append(loop_hit)
                continue
            back = ((x - loop_start) // period) * period  # whole iterations back: x in [τ(m), τ(m)+period)
            x, y = x - back, y - back  # y ≤ x + period < τ(m) + 2·period: within times[m:size]
            first = bisect_left(times, x, m, size) if x_closed else bisect_right(times, x, m, size)
            end = bisect_right(times, y, m, size) if hi_closed else bisect_left(times, y, m, size)
            out.append(first < end and hits[end] > hits[first])
    return tuple(out)


def _next(word: LassoWord, interval: Interval, arg: Vector) -> Vector:
    m, k = len(word.prefix), len(word.loop)
    return tuple(
        interval.contains(word.time(i + 1) - word.time(i)) and arg[word.canonical(i + 1)] for i in range(m + k)
    )


def truth_vector(formula: Formula, word: LassoWord) -> Vector:
    """Truth of `formula` at each canonical position 0..len(prefix)+len(loop)-1 of `word`.

    One sweep per distinct subformula (module doc): O(|formula| · n) steps of exact arithmetic for
    a word of n = len(prefix)+len(loop) positions, plus an O(log len(loop)) binary search for each
    position whose bounded window reaches past the unrolling; memory O(n) per distinct subformula.
    """
    memo: dict[Formula, Vector] = {}
    n = len(word.prefix) + len(word.loop)
    for f in formula.subformulas():
        if f in memo:
            continue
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
    """Whether `(word, position) ⊨ formula` under the point-wise semantics.

    Computes the whole truth vector (`truth_vector`: linear in the word's length up to a binary
    search per long window); `position` may be any position of the infinite word (it is folded
    onto its canonical position).

    Raises
    ------
    InputError
        If `position` is not a non-negative integer.
    """
    if isinstance(position, bool) or not isinstance(position, int) or position < 0:
        raise InputError("position", f"expected a non-negative integer, got {position!r}")
    return truth_vector(formula, word)[word.canonical(position)]
