"""Negation normal form and sound simplification (`simplify`, the one simplifier of formulas).

NNF is over `true, false, p, !p, &&, ||, X_I, U_I, R_I` (R the dual of U): `F_I φ = true U_I φ`,
`G_I φ = false R_I φ`. Negated next uses that successive timestamps differ by a positive amount:
`!X_I φ = X_J1 true || X_J2 true || X !φ` for the (at most two) pieces J of (0,∞) outside I.
"""
from __future__ import annotations

import functools
from fractions import Fraction

from .ast import (
    FALSE, TRUE, Always, And, Atom, Const, Eventually, Formula, Iff, Implies, Interval, Next, Not, Or,
    Release, Until,
)


def complement_pieces(interval: Interval) -> tuple[Interval, ...]:
    """The non-punctual intervals covering (0, ∞) minus `interval` (time differences are positive)."""
    pieces = []
    if interval.lo > 0:
        pieces.append(Interval(Fraction(0), interval.lo, True, not interval.lo_closed))
    if interval.hi is not None:
        pieces.append(Interval(interval.hi, None, not interval.hi_closed, False))
    return tuple(pieces)


def _disj(parts: list[Formula]) -> Formula:
    out = parts[0]
    for p in parts[1:]:
        out = Or(out, p)
    return out


def _needs(f: Formula, negate: bool) -> tuple[tuple[Formula, bool], ...]:
    """The (subformula, negated?) normal forms that the normal form of (`f`, `negate`) is built from."""
    if isinstance(f, (Const, Atom)):
        return ()
    if isinstance(f, Not):
        return ((f.arg, not negate),)
    if isinstance(f, (And, Or, Until, Release)):
        return ((f.left, negate), (f.right, negate))
    if isinstance(f, Implies):  # a -> b = !a || b
        return ((f.left, not negate), (f.right, negate))
    if isinstance(f, Iff):  # (a && b) || (!a && !b), negated (!a || !b) && (a || b)
        return ((f.left, False), (f.left, True), (f.right, False), (f.right, True))
    if isinstance(f, Next):
        return ((f.arg, negate),)
    if isinstance(f, (Eventually, Always)):  # true U_I a, false R_I a
        return ((f.arg, negate),)
    raise TypeError(f"unknown formula node {type(f).__name__}")


def _build(f: Formula, negate: bool, got: list[Formula]) -> Formula:
    """The normal form of (`f`, `negate`) from the normal forms `got` of `_needs(f, negate)`."""
    if isinstance(f, Const):
        return Const(f.value != negate)
    if isinstance(f, Atom):
        return Not(f) if negate else f
    if isinstance(f, Not):
        return got[0]
    if isinstance(f, And):
        return (Or if negate else And)(*got)
    if isinstance(f, (Or, Implies)):
        return (And if negate else Or)(*got)
    if isinstance(f, Iff):
        pos_l, neg_l, pos_r, neg_r = got
        if negate:
            return And(Or(neg_l, neg_r), Or(pos_l, pos_r))
        return Or(And(pos_l, pos_r), And(neg_l, neg_r))
    if isinstance(f, Next):
        if not negate:
            return Next(got[0], f.interval)
        parts: list[Formula] = [Next(TRUE, j) for j in complement_pieces(f.interval)]
        parts.append(Next(got[0], Interval()))
        return _disj(parts)
    if isinstance(f, Eventually):
        return Release(FALSE, got[0], f.interval) if negate else Until(TRUE, got[0], f.interval)
    if isinstance(f, Always):
        return Until(TRUE, got[0], f.interval) if negate else Release(FALSE, got[0], f.interval)
    if isinstance(f, Until):
        return (Release if negate else Until)(*got, f.interval)
    assert isinstance(f, Release)
    return (Until if negate else Release)(*got, f.interval)


def to_nnf(f: Formula, negate: bool = False) -> Formula:
    """`f` (or `!f` when `negate`) in negation normal form; truth is preserved at every position.

    Iterative, and memoized on (subformula, polarity): shared subformulas are normalized once, so
    the result has at most a few times as many distinct subformulas as `f` (its tree, printed, can
    be exponentially larger: `<->` repeats both operands).
    """
    memo: dict[tuple[Formula, bool], Formula] = {}
    stack = [(f, negate)]
    while stack:
        key = stack[-1]
        if key in memo:
            stack.pop()
            continue
        needs = _needs(*key)
        missing = [n for n in needs if n not in memo]
        if missing:
            stack.extend(missing)
            continue
        stack.pop()
        memo[key] = _build(key[0], key[1], [memo[n] for n in needs])
    return memo[(f, negate)]


def _always_some_position(interval: Interval) -> bool:
    """Whether every position has a later-or-equal position at a distance in `interval`."""
    return interval.contains(0) or interval.hi is None


#: `φ && !φ = false` (and `φ || !φ = true`) is recognized for φ of at most this many nodes (the test
#: builds the NNF of !φ: unbounded, it would make long conjunctions quadratic)
COMPLEMENT_SIZE = 200


def simplify(f: Formula) -> Formula:
    """Sound local rewrites, bottom-up (the one simplifier: before and after `to_nnf`).

    Constants folded, double negation removed, `φ && φ` and `φ && !φ` merged, and the temporal
    rules of docs/compiler.md §3 (`φ U_I false = false`, `false U_I φ = φ` if 0 ∈ I else `false`,
    `F_I true = true` when every position has one at a distance in I, their duals, `X_I false =
    false`). No rule introduces an operator absent from its input, so an NNF formula stays in NNF.
    Truth is preserved at every position.
    """
    memo: dict[Formula, Formula] = {}
    size: dict[Formula, int] = {}
    for g in f.subformulas():
        size[g] = 1 + sum(size[c] for c in g.children())
        memo[g] = _simplify_node(g, memo, size[g] <= 2 * COMPLEMENT_SIZE + 1)
    return memo[f]


@functools.lru_cache(maxsize=4096)
def _negated(f: Formula) -> Formula:
    """The simplified NNF of `!f` (for recognizing φ && !φ and φ || !φ)."""
    return simplify(to_nnf(f, True))


def _simplify_node(g: Formula, memo: dict[Formula, Formula], small: bool = False) -> Formula:
    if isinstance(g, (Const, Atom)):
        return g
    if isinstance(g, Not):
        a = memo[g.arg]
        if isinstance(a, Const):
            return Const(not a.value)
        if isinstance(a, Not):
            return a.arg
        return Not(a)
    if isinstance(g, (And, Or, Implies, Iff)):
        a, b = memo[g.left], memo[g.right]
        out = simplify_boolean(type(g), a, b)
        if small and isinstance(g, (And, Or)) and type(out) is type(g) and b == _negated(a):
            return FALSE if isinstance(g, And) else TRUE      # φ && !φ = false, φ || !φ = true
        return out
    if isinstance(g, (Next, Eventually, Always)):
        a = memo[g.arg]
        if isinstance(g, (Eventually, Next)) and a == FALSE:
            return FALSE
        if isinstance(g, Always) and a == TRUE:
            return TRUE
        if isinstance(g, Eventually) and a == TRUE and _always_some_position(g.interval):
            return TRUE
        if isinstance(g, Always) and a == FALSE and _always_some_position(g.interval):
            return FALSE
        if isinstance(g, Next) and a == TRUE and g.interval.lo == 0 and g.interval.hi is None:
            return TRUE
        return type(g)(a, g.interval)
    if isinstance(g, Until):
        a, b = memo[g.left], memo[g.right]
        if b == FALSE:
            return FALSE
        if a == TRUE and b == TRUE and _always_some_position(g.interval):
            return TRUE          # some position lies at a distance in I: this one, or one far enough
        if a == FALSE:           # the witness must be the position itself
            return b if g.interval.contains(0) else FALSE
        return Until(a, b, g.interval)
    if isinstance(g, Release):
        a, b = memo[g.left], memo[g.right]
        if b == TRUE:
            return TRUE
        if a == FALSE and b == FALSE and _always_some_position(g.interval):
            return FALSE         # the dual of `true U_I true`
        if a == TRUE:            # released at once: only the position itself can be constrained
            return b if g.interval.contains(0) else TRUE
        return Release(a, b, g.interval)
    raise TypeError(f"unknown formula node {type(g).__name__}")


def simplify_boolean(cls: type, a: Formula, b: Formula) -> Formula:
    """`cls(a, b)` for a Boolean connective, with constants folded and `φ && φ`, `φ || φ` merged."""
    if cls is Implies:
        if a == FALSE or b == TRUE:
            return TRUE
        if a == TRUE:
            return b
        if b == FALSE:
            return _simplify_node(Not(a), {a: a})
        return Implies(a, b)
    if cls is Iff:
        if isinstance(a, Const) and isinstance(b, Const):
            return Const(a.value == b.value)
        if a == TRUE:
            return b
        if b == TRUE:
            return a
        return Iff(a, b)
    unit, zero = (TRUE, FALSE) if cls is And else (FALSE, TRUE)
    if a == zero or b == zero:
        return zero
    if a == unit:
        return b
    if b == unit or a == b:
        return a
    return cls(a, b)
