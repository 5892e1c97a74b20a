"""Step 1 of the compiler: the normal form (docs/compiler.md §3) and the shape queries on it.

`prepare(φ)` simplifies φ and puts it in negation normal form over `p, !p, &&, ||, X_I, U_I, R_I`,
then folds constants exactly. Every pass here is iterative (no recursion on the formula's depth):
deep formulas are compiled without `RecursionError`.
"""
from __future__ import annotations

import functools

from ...logic.ast import FALSE, TRUE, And, Atom, Const, Formula, Next, Not, Or, Release, Temporal, Until
from ...logic.normal import simplify, simplify_boolean, to_nnf

__all__ = ["prepare", "fold", "conjuncts", "maximal_temporal", "size", "sizes"]


def prepare(formula: Formula) -> Formula:
    """`formula` simplified and in negation normal form (same truth value at every position).

    Examples
    --------
    >>> from mitlkit.logic.parser import parse
    >>> str(prepare(parse("false U(0,1] p")))
    'false'
    """
    return fold(to_nnf(simplify(formula)))


#: `φ && !φ = false` is recognized for φ of at most this many nodes (the test prints the NNF of !φ:
#: unbounded, it would make long conjunctions quadratic)
COMPLEMENT_SIZE = 200


def fold(f: Formula) -> Formula:
    """Exact constant folding on an NNF formula, bottom-up (children before parents)."""
    memo: dict[Formula, Formula] = {}
    size: dict[Formula, int] = {}
    for g in f.subformulas():
        size[g] = 1 + sum(size[c] for c in g.children())
        memo[g] = _fold_node(g, memo, size[g] <= 2 * COMPLEMENT_SIZE + 1)
    return memo[f]


@functools.lru_cache(maxsize=4096)
def _negated(f: Formula) -> Formula:
    """The folded NNF of `!f` (for recognizing φ && !φ and φ || !φ)."""
    return fold(to_nnf(f, True))


def _fold_node(g: Formula, memo: dict[Formula, Formula], small: bool) -> Formula:
    if isinstance(g, (Const, Atom, Not)):
        return g
    if isinstance(g, (And, Or)):
        a, b = memo[g.left], memo[g.right]
        out = simplify_boolean(type(g), a, b)
        if small and isinstance(out, (And, Or)) and b == _negated(a):  # φ && !φ = false, φ || !φ = true
            return FALSE if isinstance(g, And) else TRUE
        return out
    if isinstance(g, Next):
        a = memo[g.arg]
        return FALSE if a == FALSE else Next(a, g.interval)
    if isinstance(g, Until):
        a, b = memo[g.left], memo[g.right]
        if b == FALSE:
            return FALSE
        if a == TRUE and b == TRUE and (g.interval.contains(0) or g.interval.hi is None):
            return TRUE  # some position lies at a distance in I: this one, or one far enough
        if a == FALSE:  # the witness must be the position itself
            return b if g.interval.contains(0) else FALSE
        return Until(a, b, g.interval)
    if isinstance(g, Release):
        a, b = memo[g.left], memo[g.right]
        if b == TRUE:
            return TRUE
        if a == FALSE and b == FALSE and (g.interval.contains(0) or g.interval.hi is None):
            return FALSE  # the dual of `true U_I true`
        if a == TRUE:  # released at once: only the position itself can be constrained
            return b if g.interval.contains(0) else TRUE
        return Release(a, b, g.interval)
    raise TypeError(f"not in negation normal form: {type(g).__name__}")  # pragma: no cover


def conjuncts(f: Formula) -> list[Formula]:
    """The conjuncts of `f`, left to right (`f` itself if it is not a conjunction)."""
    out: list[Formula] = []
    stack = [f]
    while stack:
        g = stack.pop()
        if isinstance(g, And):
            stack.append(g.right)
            stack.append(g.left)
        else:
            out.append(g)
    return out


def maximal_temporal(f: Formula) -> set[Formula]:
    """The temporal subformulas of `f` not below another temporal operator (the skeleton's bits)."""
    out: set[Formula] = set()
    stack = [f]
    seen: set[int] = set()
    while stack:
        g = stack.pop()
        if isinstance(g, Temporal):
            out.add(g)
        elif id(g) not in seen:
            seen.add(id(g))
            stack.extend(g.children())
    return out


def sizes(f: Formula) -> dict[Formula, int]:
    """The number of nodes, as a tree, of every subformula of `f` (one bottom-up pass)."""
    out: dict[Formula, int] = {}
    for g in f.subformulas():
        out[g] = 1 + sum(out[c] for c in g.children())
    return out


def size(f: Formula) -> int:
    """The number of nodes of `f` as a tree (shared subformulas counted once per occurrence)."""
    return sizes(f)[f]
