"""Hypothesis strategies for formulas, intervals and lasso words (test support; needs the `test` extra).

Reusable by any test: `formulas()` covers every operator and interval kind; `lasso_words()` makes
words whose timestamps often fall on small rationals, so interval ends are hit exactly.
"""
from __future__ import annotations

from fractions import Fraction

from hypothesis import strategies as st

from mitlkit.logic.ast import (
    FALSE, TRUE, Always, And, Atom, Eventually, Formula, Iff, Implies, Interval, Next, Not, Or, Release, Until,
)
from mitlkit.logic.words import LassoWord

ATOMS = ("p", "q", "r")

@st.composite
def intervals(draw, max_const: int = 4) -> Interval:
    """Any non-punctual interval: open/closed ends, bounded or not, rational ends."""
    lo = draw(st.builds(Fraction, st.integers(0, 2 * max_const), st.sampled_from([1, 2])))
    if draw(st.booleans()):
        return Interval(lo, None, draw(st.booleans()), False)
    width = draw(st.builds(Fraction, st.integers(1, 2 * max_const), st.sampled_from([1, 2])))
    return Interval(lo, lo + width, draw(st.booleans()), draw(st.booleans()))


def formulas(atoms: tuple[str, ...] = ATOMS, max_leaves: int = 8) -> st.SearchStrategy[Formula]:
    """Formulas over `atoms` with every connective and temporal operator."""
    leaves = st.one_of(st.sampled_from([Atom(a) for a in atoms]), st.sampled_from([TRUE, FALSE]))

    def extend(children: st.SearchStrategy[Formula]) -> st.SearchStrategy[Formula]:
        iv = intervals()
        return st.one_of(
            st.builds(Not, children),
            st.builds(And, children, children),
            st.builds(Or, children, children),
            st.builds(Implies, children, children),
            st.builds(Iff, children, children),
            st.builds(Next, children, iv),
            st.builds(Eventually, children, iv),
            st.builds(Always, children, iv),
            st.builds(Until, children, children, iv),
            st.builds(Release, children, children, iv),
        )

    return st.recursive(leaves, extend, max_leaves=max_leaves)


@st.composite
def lasso_words(draw, atoms: tuple[str, ...] = ATOMS, max_prefix: int = 4, max_loop: int = 4) -> LassoWord:
    """Lasso words with small rational gaps (some below 1, some above the typical interval widths)."""
    gap = st.builds(Fraction, st.integers(1, 8), st.sampled_from([1, 2, 4]))
    letter = st.frozensets(st.sampled_from(atoms))
    n_prefix = draw(st.integers(0, max_prefix))
    n_loop = draw(st.integers(1, max_loop))
    t = draw(st.builds(Fraction, st.integers(0, 2), st.sampled_from([1, 2])))
    entries = []
    for _ in range(n_prefix + n_loop):
        entries.append((t, draw(letter)))
        t += draw(gap)
    shift = t - entries[n_prefix][0]
    return LassoWord(tuple(entries[:n_prefix]), tuple(entries[n_prefix:]), shift)
