"""The reference point-wise semantics: hand-computed cases and semantic identities."""
from fractions import Fraction

import pytest
from hypothesis import given, settings

from mitlkit.logic.ast import TRUE, Always, Eventually, Not, Release, Until, Or, Atom
from mitlkit.logic.normal import simplify, to_nnf
from mitlkit.logic.parser import parse
from mitlkit.logic.semantics import evaluate, truth_vector
from tests.support.strategies import formulas, intervals, lasso_words
from mitlkit.logic.words import LassoWord

W = LassoWord.periodic

# The paper's WTS example (Fig. 1): r1 = (s0,0)(s1,1)(s0,3)(s1,4)(s0,6)...,
# r2 = (s0,0)(s1,1)(s2,2.5)(s1,3)(s0,5)... with L(s0) = {green}.
R1 = W([], [(0, ["green"]), (1, [])], 3)
R2 = W([], [(0, ["green"]), (1, []), ("5/2", []), (3, [])], 5)


def ev(text, word, i=0):
    return evaluate(parse(text), word, i)


def test_paper_example_runs():
    assert ev("F[2,5] green", R1)  # green at 3.0
    assert not ev("G[0,5] green", R2)  # green only at 0.0 and 5.0 within [0,5]
    assert not ev("G[0,5] green", R1)
    assert ev("F[2,5] green", R2)  # green again at 5.0 (closed end)
    assert not ev("F[2,5) green", R2)


@pytest.mark.parametrize(
    "text, expected",
    [
        ("F[3,4] green", True), ("F(3,4] green", False), ("F[2,3) green", False), ("F[2,3] green", True),
        ("F(2,3) green", False), ("F(0,3) green", False), ("F(0,3] green", True), ("F[0,1) green", True),
        ("F(1,inf) green", True), ("G(0,3) !green", True), ("G(0,3] !green", False),
        ("X[1,2] !green", True), ("X(1,2] !green", False), ("X[0,1) !green", False),
        ("X X[2,2.5] green", True), ("X X(2,2.5] green", False),
        ("G F[0,3] green", True), ("G F[0,2] green", True), ("G F[0,2) green", False), ("G F(2,3] green", False), ("G F[2,3] green", True),
        ("F G green", False), ("G F green", True), ("!green U[0,1] green", True),
        ("green U[1,2] !green", True), ("green U(1,2] !green", False),
        ("green R !green", False), ("false R[0,1) green", True), ("false R[0,1] green", False),
    ],
)
def test_boundaries_on_r1(text, expected):
    assert ev(text, R1) is expected


def test_positions_in_the_loop_repeat():
    f = parse("F[1,2] green")
    assert [evaluate(f, R1, i) for i in range(6)] == [False, True] * 3


def test_unbounded_until_on_loops():
    w = W([(0, ["p"]), (1, ["p"])], [(2, ["p"]), (3, ["p", "q"])], 2)
    assert ev("p U[5,inf) q", w)  # q at 5, 7, ...
    assert ev("p U(5,inf) q", w)  # q at 7
    assert not ev("p U[5,inf) r", w)
    w2 = W([], [(0, ["p"]), (1, []), (2, ["q"])], 3)
    assert not ev("p U[1,inf) q", w2)  # p fails at time 1 before any q
    assert ev("(p || !q) U[1,inf) q", w2)


def test_unbounded_lower_bound_response():
    dense = W([], [(0, ["p"]), ("1/2", ["p"]), (1, ["p", "q"])], Fraction(3, 2))
    assert ev("G (p -> F[1,inf) q)", dense)
    assert not ev("G (p -> F[2,inf) q) && F G !q", dense)


def test_next_at_the_loop_seam():
    w = W([(0, [])], [(1, ["p"]), (3, [])], 4)  # times 0,1,3,5,7,9,...
    assert ev("X[1,1.5] p", w)
    assert ev("X X[2,3) !p", w)  # 1 -> 3 is a gap of 2, and nothing holds at 3
    assert not ev("X X(2,3) !p", w)
    assert ev("X[2,3) p", w, 2)  # 3 -> 5 crosses the seam
    assert not ev("X[0,2) p", w, 2)


def test_shift_invariance_of_canonical_positions():
    f = parse("G[0,2] (p -> F(0,1] q)")
    w = W([(0, ["p"])], [("1/2", ["q"]), ("3/2", ["p"]), (2, ["q"])], 2)
    vec = truth_vector(f, w)
    for i in range(12):
        assert evaluate(f, w, i) == vec[w.canonical(i)]


@pytest.mark.slow
@settings(max_examples=150, deadline=None)
@given(formulas(max_leaves=5), lasso_words())
def test_nnf_and_simplify_preserve_truth(f, w):
    expected = truth_vector(f, w)
    assert truth_vector(to_nnf(f), w) == expected
    assert truth_vector(simplify(f), w) == expected
    assert truth_vector(to_nnf(f, negate=True), w) == tuple(not x for x in expected)


@pytest.mark.slow
@settings(max_examples=150, deadline=None)
@given(formulas(max_leaves=3), formulas(max_leaves=3), intervals(), lasso_words())
def test_identities(a, b, i, w):
    tv = lambda f: truth_vector(f, w)  # noqa: E731
    assert tv(Always(a, i)) == tv(Not(Eventually(Not(a), i)))
    assert tv(Eventually(a, i)) == tv(Until(TRUE, a, i))
    assert tv(Release(a, b, i)) == tv(Not(Until(Not(a), Not(b), i)))
    assert tv(Eventually(Or(a, b), i)) == tv(Or(Eventually(a, i), Eventually(b, i)))


@settings(max_examples=100, deadline=None)
@given(lasso_words(), intervals())
def test_eventually_matches_brute_force(w, i):
    """F_I p at position 0 by scanning far enough ahead (times diverge, so a finite scan decides)."""
    horizon = (i.hi if i.hi is not None else i.lo) + 3 * w.shift + w.time(len(w.prefix) + len(w.loop))
    n = 0
    while w.time(n) <= horizon:
        n += 1
    brute = any(i.contains(w.time(j) - w.time(0)) and "p" in w.letter(j) for j in range(n))
    if i.hi is None and not brute:
        brute = any("p" in w.letter(j) for j in range(len(w.prefix), len(w.prefix) + len(w.loop))) and any(
            i.contains(w.time(j) - w.time(0)) and "p" in w.letter(j) for j in range(n, n + 4 * len(w.loop) + 4))
    assert evaluate(Eventually(Atom("p"), i), w) == brute


def test_a_long_chain_and_a_small_period():
    """Hand-computed: goal only at the last of 3,001 positions; bounds far beyond the period."""
    n = 3000
    w = LassoWord(tuple((i, frozenset()) for i in range(n)), ((n, frozenset({"goal"})),), 1)
    assert ev("F goal", w) and ev(f"F[{n},{n + 1}) goal", w) and ev(f"F[{n - 1},{n}] goal", w, 1)
    assert not ev(f"F[0,{n}) goal", w) and not ev("G !goal", w) and not ev(f"F[0,{n - 1}) goal", w, 1)
    assert truth_vector(parse("G F goal"), w) == (True,) * (n + 1)
    assert truth_vector(parse("!goal U[0,2] goal"), w) == (False,) * (n - 2) + (True,) * 3
    loop = W([], [(0, ["p"]), ("1/10", [])], "1/5")  # p at 0, 1/5, 2/5, ...
    assert ev("F[1000,1000.05] p", loop) and not ev("F(1000,1000.05] p", loop)
    assert not ev("F[999.9,1000) p", loop) and ev("F[999.9,1000] p", loop)
    assert ev("G[0,1000000] (p | X[0,0.2) p)", loop)  # a million periods, no unrolling
