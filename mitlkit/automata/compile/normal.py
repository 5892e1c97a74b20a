"""Step 1 of the compiler: the normal form (docs/compiler.md §3) and the shape queries on it.

`prepare(φ)` simplifies φ, puts it in negation normal form over `p, !p, &&, ||, X_I, U_I, R_I`
and simplifies again (`logic.normal.simplify`, which keeps NNF). Every pass here is iterative (no
recursion on the formula's depth): deep formulas are compiled without `RecursionError`.
"""
from __future__ import annotations

from ...logic.ast import And, Formula, Temporal
from ...logic.normal import simplify, to_nnf

__all__ = ["prepare", "conjuncts", "maximal_temporal", "size", "sizes"]


def prepare(formula: Formula) -> Formula:
    """`formula` simplified and in negation normal form (same truth value at every position).

    Examples
    --------
    >>> from mitlkit.logic.parser import parse
    >>> str(prepare(parse("false U(0,1] p")))
    'false'
    """
    return simplify(to_nnf(simplify(formula)))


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
