"""MITL truth on a lasso timed word in linear time: the witness re-check's formula evaluation.

The reference semantics (`mitlkit.logic.semantics`) scans forward from every position, which is
quadratic in the word's length for an unbounded `F`/`U` (a witness of 100,000 positions would
take hours). This evaluation gives the same point-wise, non-strict answer (`φ1 U_I φ2` at i: some
j ≥ i with τ(j)−τ(i) ∈ I, φ2 at j, φ1 on i ≤ k < j) by one sweep per temporal operator, and is
differentially tested against the reference semantics (tests/test_emptiness.py).

Why a sweep is exact: times are scaled to integers (the LCM of every denominator of the word
and the formula), and the word is unrolled over its canonical positions and two more loop
iterations. Because τ increases, the window of positions j with τ(j)−τ(i) ∈ I moves right as i
does (two pointers); `next_fail[i]` (the first position ≥ i where φ1 fails, one backward pass)
bounds j from above, and prefix sums of φ2 tell in O(1) whether φ2 holds somewhere in the
remaining range. If φ1 fails after i it does so within a loop iteration, inside the unrolled
part; if it never fails, the window may reach past the unrolled part, where only loop positions
lie: its part there is moved back by whole loop iterations (the letters repeat, the times shift
by the period) into the first two iterations and looked up by bisection (or, if longer than a
period or unbounded, holds φ2 iff the loop does). Total: O(|φ| · (n + log n per position)),
whatever the interval bounds, with memory linear in the word's length.

Examples:
    >>> from mitlkit.logic.parser import parse
    >>> from mitlkit.logic.words import LassoWord
    >>> w = LassoWord(((0, {"a"}), (1, set())), ((2, {"goal"}),), 1)
    >>> truth_at_zero(parse("F goal"), w), truth_at_zero(parse("F[0,1] goal"), w), truth_at_zero(parse("a U goal"), w)
    (True, False, False)
"""
from __future__ import annotations

import math
from bisect import bisect_left, bisect_right
from fractions import Fraction

from ...logic.ast import (
    Always, And, Atom, Const, Eventually, Formula, Iff, Implies, Interval, Next, Not, Or, Release, Until,
)
from ...errors import InternalCheckError
from ...logic.words import LassoWord

Vector = list[bool]


class _ScaledWord:
    """The word's times as integers (times `scale`) and its unrolled positions."""

    def __init__(self, word: LassoWord, scale: int):
        self.m, self.k = len(word.prefix), len(word.loop)
        self.n = self.m + self.k
        self.scale = scale
        self.times = [int(t * scale) for t, _ in word.prefix + word.loop]
        self.shift = int(word.shift * scale)
        self.letters = [a for _, a in word.prefix + word.loop]

    def canonical(self, j: int) -> int:
        return j if j < self.m else self.m + (j - self.m) % self.k

    def time(self, j: int) -> int:
        if j < self.n:
            return self.times[j]
        q, r = divmod(j - self.m, self.k)
        return self.times[self.m + r] + q * self.shift

    def unrolled_times(self, length: int) -> list[int]:
        if length <= self.n:
            return self.times[:length]
        loop = self.times[self.m:]
        out = list(self.times)
        q = 1
        while len(out) < length:
            base = q * self.shift
            out.extend(t + base for t in loop)
            q += 1
        return out[:length]


def _bounds(interval: Interval, scale: int) -> tuple[int, int | None]:
    lo = interval.lo * scale
    hi = None if interval.hi is None else interval.hi * scale
    if lo.denominator != 1 or (hi is not None and hi.denominator != 1):  # pragma: no cover - scale is their LCM
        raise InternalCheckError("interval bound not on the integer time grid")
    return int(lo), None if hi is None else int(hi)


def _until(w: _ScaledWord, interval: Interval, left: Vector, right: Vector) -> Vector:
    """Truth of `left U_interval right` at the canonical positions."""
    a, b = _bounds(interval, w.scale)
    lo_closed, hi_closed = interval.lo_closed, interval.hi_closed
    m, k, n = w.m, w.k, w.n
    length = n + 2 * k  # the canonical positions and two more loop iterations
    times = w.unrolled_times(length)
    canon = w.canonical
    count = [0] * (length + 1)  # count[j] = number of positions < j where `right` holds
    c = 0
    for j in range(length):
        c += right[canon(j)]
        count[j + 1] = c
    next_fail = [length] * length  # first position >= j where `left` fails (length: none before it)
    nxt = length
    for j in range(length - 1, -1, -1):
        if not left[canon(j)]:
            nxt = j
        next_fail[j] = nxt
    in_loop = count[n] > count[m]  # `right` holds somewhere in the loop
    loop_times = times[m:m + 2 * k]  # two iterations: times in [τ(m), τ(m) + 2·shift)
    shift, start = w.shift, times[m]
    out = [False] * n
    first = 0  # first position (< length) whose delay from i is not below the interval
    end = 0  # first position (≤ length) whose delay from i is above the interval
    for i in range(n):
        ti = times[i]
        first = max(first, i)
        while first < length and (times[first] - ti < a or (times[first] - ti == a and not lo_closed)):
            first += 1
        if b is None:
            end = length
        else:
            end = max(end, i)
            while end < length and (times[end] - ti < b or (times[end] - ti == b and hi_closed)):
                end += 1
        upper = min(end - 1, next_fail[i])  # φ2 may hold at the first position where φ1 fails
        if first <= upper and count[upper + 1] > count[first]:
            out[i] = True
        elif next_fail[i] == length and end == length:
            # φ1 holds on [i, length), which holds a whole loop iteration: it holds forever, and the
            # window goes on past the unrolled positions, into loop positions only
            if b is None:
                out[i] = in_loop
                continue
            lo, lo_in = (ti + a, lo_closed) if ti + a >= times[-1] else (times[-1], False)  # past position length-1
            hi = ti + b
            q = (lo - start) // shift  # the same window, whole iterations earlier: in the first two
            lo, hi = lo - q * shift, hi - q * shift
            if hi - lo > shift:
                out[i] = in_loop
                continue
            x = bisect_left(loop_times, lo) if lo_in else bisect_right(loop_times, lo)
            y = bisect_right(loop_times, hi) if hi_closed else bisect_left(loop_times, hi)
            out[i] = x < y and count[m + y] > count[m + x]
    return out


def _next(w: _ScaledWord, interval: Interval, arg: Vector) -> Vector:
    a, b = _bounds(interval, w.scale)
    out = []
    for i in range(w.n):
        d = w.time(i + 1) - w.time(i)
        inside = (d > a or (d == a and interval.lo_closed)) and (b is None or d < b or (d == b and interval.hi_closed))
        out.append(inside and arg[w.canonical(i + 1)])
    return out


def _scale_of(formula: Formula, word: LassoWord) -> int:
    dens = [t.denominator for t, _ in word.prefix + word.loop] + [word.shift.denominator]
    for f in formula.subformulas():
        interval = getattr(f, "interval", None)
        if interval is not None:
            dens += [Fraction(c).denominator for c in interval.constants()]
    return math.lcm(1, *dens)


def truth_vector(formula: Formula, word: LassoWord) -> tuple[bool, ...]:
    """Truth of `formula` at each canonical position 0..len(prefix)+len(loop)-1 of `word`."""
    w = _ScaledWord(word, _scale_of(formula, word))
    n = w.n
    memo: dict[Formula, Vector] = {}
    for f in formula.subformulas():
        if f in memo:
            continue
        if isinstance(f, Const):
            v = [f.value] * n
        elif isinstance(f, Atom):
            v = [f.name in a for a in w.letters]
        elif isinstance(f, Not):
            v = [not x for x in memo[f.arg]]
        elif isinstance(f, And):
            v = [x and y for x, y in zip(memo[f.left], memo[f.right])]
        elif isinstance(f, Or):
            v = [x or y for x, y in zip(memo[f.left], memo[f.right])]
        elif isinstance(f, Implies):
            v = [(not x) or y for x, y in zip(memo[f.left], memo[f.right])]
        elif isinstance(f, Iff):
            v = [x == y for x, y in zip(memo[f.left], memo[f.right])]
        elif isinstance(f, Next):
            v = _next(w, f.interval, memo[f.arg])
        elif isinstance(f, Eventually):
            v = _until(w, f.interval, [True] * n, memo[f.arg])
        elif isinstance(f, Always):
            v = [not x for x in _until(w, f.interval, [True] * n, [not x for x in memo[f.arg]])]
        elif isinstance(f, Until):
            v = _until(w, f.interval, memo[f.left], memo[f.right])
        elif isinstance(f, Release):
            v = [not x for x in _until(w, f.interval, [not x for x in memo[f.left]], [not x for x in memo[f.right]])]
        else:
            raise InternalCheckError(f"unknown formula node {type(f).__name__}")
        memo[f] = v
    return tuple(memo[formula])


def truth_at_zero(formula: Formula, word: LassoWord) -> bool:
    """Whether `(word, 0) ⊨ formula` (point-wise semantics), in time linear in the word's length."""
    return truth_vector(formula, word)[0]
