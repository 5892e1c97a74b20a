"""The MITL → TBA compiler (mitlkit/automata/compile/, docs/compiler.md).

* exact automata, computed by hand, for the small formulas the docs explain;
* hand-written lasso words for the adversarial families (strict/non-strict ends, ends exactly on a
  timestamp, obligations at every position, unbounded lower bounds, X with intervals, negated X,
  U inside R and R inside U), each checked against the reference semantics;
* the group bounds: words that need exactly the proven number of groups (one fewer fails);
* the reductions and the public API.

A disagreement prints the formula and the word as JSON.
"""
from __future__ import annotations

import json
import math
from fractions import Fraction as Fr

import pytest

import mitlkit
from mitlkit.automata.compile import compile_tba, prepare
from mitlkit.errors import CompileBudgetExceeded
from mitlkit.automata.components import release_groups, until_groups
from mitlkit.automata.tba import ClockConstraint as C
from mitlkit.automata.tba import TimedBuchiAutomaton
from mitlkit.errors import MitlkitError
from mitlkit.logic.ast import Interval
from mitlkit.logic.parser import parse
from mitlkit.logic.semantics import evaluate
from mitlkit.logic.words import LassoWord


def W(prefix, loop, shift) -> LassoWord:
    return LassoWord.periodic(prefix, loop, shift)


def agree(text: str, words, expect_both: bool = True) -> None:
    """The compiled automaton decides every word as the semantics does (and both verdicts occur)."""
    formula = parse(text)
    tba = compile_tba(formula)
    verdicts, bad = set(), []
    for w in words:
        expected, got = evaluate(formula, w), tba.accepts(w)
        verdicts.add(expected)
        if expected != got:
            bad.append(f"formula: {text}\n  word: {json.dumps(w.to_json())}\n  semantics {expected}, automaton {got}")
    assert not bad, "\n".join(bad)
    if expect_both:
        assert verdicts == {True, False}, f"{text}: the words do not separate the formula ({verdicts})"


def edge_set(tba: TimedBuchiAutomaton) -> set[tuple]:
    return {(e.source, e.target, e.letter_guard_text(), tuple(str(c) for c in e.constraints), tuple(sorted(e.resets)))
            for e in tba.edges}


# -- exact small automata ---------------------------------------------------------------------------

def test_location_labelled_form_keeps_the_language():
    import random

    from tests.support.generate import random_lasso_word

    rng = random.Random(3)
    for text in ["F[1,2] green", "G (p -> F[0,1] q)", "X[1,2] q", "p U(1,3] q", "G F p", "!X[1,2] p"]:
        tba = compile_tba(parse(text))
        ll = tba.to_location_labelled()
        atoms = sorted(tba.ap) or ["p"]
        for _ in range(25):
            w = random_lasso_word(rng, atoms)
            assert ll.accepts(w) == tba.accepts(w), (text, w.to_json())


def test_g_0_5_green_is_two_locations():
    """G[0,5] green: one window opened at time 0 (clock never reset): q0 demands green while
    c <= 5 and leaves for the done location q1 once c > 5."""
    tba = compile_tba(parse("G[0,5] green"))
    assert tba.locations == ("q0", "q1") and tba.clocks == ("c",) and tba.acceptance == ()
    assert edge_set(tba) == {
        ("q0", "q0", "green", ("c <= 5",), ()),
        ("q0", "q1", "true", ("c > 5",), ()),
        ("q1", "q1", "true", (), ()),
    }


@pytest.mark.parametrize("b", [1, 3, Fr(5, 2)])
def test_f_0_b_p_is_two_locations(b):
    """F[0,b] p: l = 0, one group, eager discharge; the loop keeps the obligation while c <= b."""
    tba = compile_tba(parse(f"F[0,{b}] p"))
    s = str(C("c", "<=", b))
    assert tba.locations == ("q0", "q1") and tba.clocks == ("c",) and tba.acceptance == ()
    assert edge_set(tba) == {("q0", "q0", "true", (s,), ()), ("q0", "q1", "p", (s,), ()), ("q1", "q1", "true", (), ())}


def test_g_f_p_is_two_locations_no_clock():
    """G F p: G is opened at 0 and never ends (no clock); F p under it is raised at every
    position: q0 = nothing owed (accepting), q1 = p owed. 4 edges, one Büchi set {q0}."""
    tba = compile_tba(parse("G F p"))
    assert tba.locations == ("q0", "q1") and tba.clocks == ()
    assert tba.acceptance == (frozenset({"q0"}),)
    assert edge_set(tba) == {("q0", "q0", "p", (), ()), ("q0", "q1", "true", (), ()),
                             ("q1", "q0", "p", (), ()), ("q1", "q1", "true", (), ())}


def test_p_until_0_3_q_is_two_locations():
    tba = compile_tba(parse("p U[0,3] q"))
    assert tba.locations == ("q0", "q1") and tba.clocks == ("c",) and tba.acceptance == ()
    assert edge_set(tba) == {("q0", "q0", "p", ("c <= 3",), ()), ("q0", "q1", "q", ("c <= 3",), ()),
                             ("q1", "q1", "true", (), ())}


def test_x_1_2_q_is_three_locations():
    """X[1,2] q: read position 0, then position 1 with 1 <= c <= 2 (c = τ1 − τ0, no reset needed)."""
    tba = compile_tba(parse("X[1,2] q"))
    assert tba.locations == ("q0", "q1", "q2") and tba.clocks == ("c",)
    assert edge_set(tba) == {("q0", "q1", "true", (), ()), ("q1", "q2", "q", ("c <= 2", "c >= 1"), ()),
                             ("q2", "q2", "true", (), ())}


def test_strict_ends_appear_in_guards():
    tba = compile_tba(parse("F(1,2) q"))
    assert edge_set(tba) == {("q0", "q0", "true", ("c < 2",), ()), ("q0", "q1", "q", ("c < 2", "c > 1"), ()),
                             ("q1", "q1", "true", (), ())}


def test_constants_and_literals():
    true, false, p = compile_tba(parse("true")), compile_tba(parse("false")), compile_tba(parse("p && !q"))
    w = W([], [(0, ["p"])], 1)
    assert true.accepts(w) and not false.accepts(w) and p.accepts(w)
    assert len(false.locations) == 1 and not false.edges
    assert not compile_tba(parse("p && !p")).edges
    assert not compile_tba(parse("F[0,1] p && G[0,2] !p")).accepts(w)


def test_response_sizes():
    """G(p -> F[0,c] q): one group (l = 0) with one clock: 2 locations."""
    tba = compile_tba(parse("G (p -> F[0,2] q)"))
    assert len(tba.locations) == 2 and len(tba.clocks) == 1 and tba.acceptance == ()
    six = " && ".join(f"G (p{i} -> F[0,2] q{i})" for i in range(6))
    tba6 = compile_tba(parse(six))
    assert len(tba6.locations) == 2 ** 6 and len(tba6.clocks) == 6


def test_top_level_obligations_need_no_resets():
    """Temporal subformulas required only at position 0 use one clock started at 0, never reset."""
    for text in ["F[1,2] p", "G[1,3] p", "p U(1,2] q", "p R[2,3) q", "F[1,2] p && G[0,4] q", "X[1,2] p"]:
        tba = compile_tba(parse(text))
        assert all(not e.resets for e in tba.edges), text


# -- adversarial families, hand-written words ---------------------------------------------------------

def q_at(*times, shift=10, first=0):
    """q exactly at the given times (one position each), a q-free position at `first` and after."""
    entries = ([] if first in times else [(first, [])]) + [(t, ["q"]) for t in times]
    last = max([first, *times])
    return W(entries, [(last + 1, [])], shift)


ENDPOINT_WORDS = [
    q_at(1), q_at(2), q_at(Fr(1, 2)), q_at(Fr(5, 2)), q_at(Fr(3, 2)), q_at(), q_at(Fr(1, 2), Fr(5, 2)),
    q_at(Fr(3, 2), first=Fr(1, 2)), q_at(Fr(5, 2), first=Fr(1, 2)), q_at(3, first=1), q_at(0),
    W([], [(0, ["q"])], 1), W([], [(0, ["q"])], 2), W([], [(0, [])], 1),
]


@pytest.mark.parametrize("text", ["F[1,2] q", "F(1,2) q", "F[1,2) q", "F(1,2] q", "F[0,1] q", "F(0,1] q",
                                  "F[2,inf) q", "F(2,inf) q", "F(0,inf) q", "F q"])
def test_eventually_strict_and_non_strict_ends(text):
    agree(text, ENDPOINT_WORDS)


def test_endpoint_verdicts_by_hand():
    f = lambda t: compile_tba(parse(t))  # noqa: E731
    assert f("F[1,2] q").accepts(q_at(1)) and f("F[1,2] q").accepts(q_at(2))
    assert not f("F(1,2] q").accepts(q_at(1)) and f("F(1,2] q").accepts(q_at(2))
    assert f("F[1,2) q").accepts(q_at(1)) and not f("F[1,2) q").accepts(q_at(2))
    assert not f("F(1,2) q").accepts(q_at(1)) and not f("F(1,2) q").accepts(q_at(2))
    assert not f("F(1,2) q").accepts(q_at(Fr(3, 2), first=Fr(1, 2)))  # first time is 1/2: distance 1
    assert f("F(1,2) q").accepts(q_at(2, first=Fr(1, 2)))  # distance 3/2
    assert not f("F(1,2) q").accepts(q_at(Fr(5, 2), first=Fr(1, 2)))  # distance 2: excluded
    assert f("F[0,1] q").accepts(q_at(0)) and not f("F(0,1] q").accepts(q_at(0))


@pytest.mark.parametrize("text", ["G[1,2] !q", "G(1,2) !q", "G[1,2) !q", "G(1,2] !q", "G(0,2] !q", "G[0,1] !q"])
def test_always_strict_and_non_strict_ends(text):
    agree(text, ENDPOINT_WORDS)


def dense(props_at, period=Fr(1, 4), n=8):
    """A loop of n positions `period` apart; props_at(k) gives the letter of position k."""
    return W([], [(k * period, props_at(k)) for k in range(n)], n * period)


RESPONSE_WORDS = [
    dense(lambda k: ["p"] + (["q"] if k % 4 == 0 else [])),           # p everywhere, q every 1
    dense(lambda k: ["p"] + (["q"] if k % 8 == 0 else [])),           # q every 2
    dense(lambda k: ["p"] + (["q"] if k % 8 in (0, 1) else []), n=8),  # q twice every 2
    dense(lambda k: ["p"] + (["q"] if k == 0 else []), n=12),          # q every 3
    dense(lambda k: ["p"] if k % 2 else ["q"], Fr(1, 2), 4),
    dense(lambda k: ["p", "q"] if k == 0 else ["p"], Fr(1, 3), 6),     # q every 2 (thirds)
    dense(lambda k: ["p", "q"] if k == 0 else ["p"], Fr(1, 3), 7),     # q every 7/3
    W([(0, ["p"])], [(1, ["q"]), (3, ["p"]), (4, [])], 4),
    W([(0, ["p"]), (Fr(1, 2), ["p"])], [(2, ["q"]), (Fr(5, 2), [])], 3),
    W([], [(0, ["p"]), (2, ["q"])], 3),
    W([], [(0, ["p"]), (Fr(5, 2), ["q"])], 3),
    W([], [(0, [])], 1),
]


@pytest.mark.parametrize("text", ["G (p -> F[1,2] q)", "G (p -> F(1,2) q)", "G (p -> F[1,2) q)",
                                  "G (p -> F(1,2] q)", "G (p -> F[0,1] q)", "G (p -> F(0,1] q)",
                                  "G (p -> F[1/2,1] q)", "G (p -> F[2,3] q)"])
def test_response_with_obligations_at_every_position(text):
    agree(text, RESPONSE_WORDS)


@pytest.mark.parametrize("text", ["G (p -> F[2,inf) q)", "G (p -> F(2,inf) q)", "G F[1,inf) q",
                                  "G (p -> F(0,inf) q)", "F G[2,inf) p"])
def test_unbounded_lower_bounds(text):
    agree(text, RESPONSE_WORDS + [
        W([(0, ["p"]), (1, ["q"])], [(2, [])], 1),
        W([(0, ["p"]), (2, ["q"])], [(3, [])], 1),
        W([(0, ["p"]), (Fr(5, 2), ["q"])], [(3, ["p"])], 1),
    ])


NEXT_WORDS = [
    W([(0, [])], [(1, ["p"])], 1), W([(0, [])], [(2, ["p"])], 2), W([(0, [])], [(Fr(1, 2), ["p"])], 3),
    W([(0, [])], [(3, ["p"])], 3), W([(0, [])], [(Fr(3, 2), ["p"])], 1), W([(0, [])], [(1, [])], 1),
    W([(0, [])], [(Fr(3, 2), [])], 1), W([], [(0, ["p"])], 1), W([], [(0, ["p"])], 2),
    W([], [(0, ["p"]), (Fr(1, 2), [])], 1), W([(5, ["p"])], [(7, ["p"])], 1),
]


@pytest.mark.parametrize("text", ["X[1,2] p", "X(1,2) p", "X[1,2) p", "X(1,2] p", "X[0,1) p", "X(1,inf) p",
                                  "X p", "!X[1,2] p", "!X(1,2] p", "!X p", "G X[1/2,1] p", "G (p -> X(0,1] !p)",
                                  "X[1,2] X[1,2] p", "X[0,1] (p U[0,1] !p)"])
def test_next_with_intervals(text):
    agree(text, NEXT_WORDS, expect_both=False)


def test_next_verdicts_by_hand():
    tba = compile_tba(parse("!X[1,2] p"))
    assert not tba.accepts(NEXT_WORDS[0]) and not tba.accepts(NEXT_WORDS[1])  # next p at 1 and at 2
    assert tba.accepts(NEXT_WORDS[2]) and tba.accepts(NEXT_WORDS[3])  # next at 1/2 and at 3
    assert tba.accepts(NEXT_WORDS[5])  # next at 1 without p


NESTED_WORDS = RESPONSE_WORDS + [
    dense(lambda k: [["p", "r"], ["q"], ["r"], ["p", "q", "r"], [], ["r"], ["q", "r"], ["p"]][k], Fr(1, 2)),
    dense(lambda k: ["r"] + (["q"] if k % 3 == 0 else []) + (["p"] if k % 2 == 0 else []), Fr(1, 2), 6),
    W([(0, ["r"]), (1, ["p", "r"])], [(2, ["q", "r"]), (3, ["r"])], 2),
    W([(0, ["p"]), (Fr(1, 2), ["r"]), (2, ["q"])], [(3, ["r"])], 1),
    W([], [(0, ["p", "r"]), (1, ["q"]), (Fr(5, 2), ["r"])], 3),
]


@pytest.mark.parametrize("text", ["(p U[1,2] q) R[0,3] r", "p U[0,2] (q R[1,3] r)", "(p U(0,1] q) R r",
                                  "G (r -> (p U[1,2] q))", "p R(1,2) (q U[0,1] p)", "(q R[1/2,2] p) U(1,3] r",
                                  "(p U[1,2] q) U[0,3] r", "p R[0,2] (q R(1,3) r)", "G (q -> F[1,2] (p && F[1/2,1] r))",
                                  "F[0,2] (p U[1,2] q)", "G (p -> G[1,2] q)", "G (p -> (q R[0,1] r))"])
def test_until_inside_release_and_release_inside_until(text):
    agree(text, NESTED_WORDS, expect_both=False)


# -- the group bounds ---------------------------------------------------------------------------------

def test_group_bounds():
    assert until_groups(Interval(0, 3)) == 1 and until_groups(Interval(0, None)) == 1
    assert until_groups(Interval(2, None)) == 2
    assert until_groups(Interval(1, 2)) == 3 and until_groups(Interval(2, 3)) == 5
    assert until_groups(Interval(Fr(1, 2), 2)) == 3 and until_groups(Interval(Fr(5, 2), 3)) == 11
    assert release_groups(Interval(0, 2)) == 1 and release_groups(Interval(1, 2)) == 2
    assert release_groups(Interval(1, 3)) == 2 and release_groups(Interval(3, 4)) == 4
    assert release_groups(Interval(1, None)) == 1


def until_bound_word(l: Fr, u: Fr) -> tuple[LassoWord, int]:
    """A word where G(p -> F[l,u] q) holds and every obligation has exactly one witness, all distinct,
    with 2⌈l/(u−l)⌉ + 1 of them pending at once (docs/compiler.md, "U: the bound is tight").

    f0 = 0, W0 = u − δ; then f(g+1) = W(g) − l + ε and W(g+1) = f(g) + u + ε: first members two
    groups apart are d + 2ε apart, and a position just before W0 sees every f(g) < W0 pending.
    """
    d = u - l
    eps, delta = d / 1000, d / 100
    f, w = [Fr(0)], [u - delta]
    while True:
        nf, nw = w[-1] - l + eps, f[-1] + u + eps
        if nf >= w[0]:
            break
        f.append(nf)
        w.append(nw)
    n = len(f)
    entries = sorted([(t, ["p"]) for t in f] + [(t, ["q"]) for t in w] + [(w[0] - delta / 2, [])])
    last = entries[-1][0]
    return W(entries, [(last + 1, [])], 1), n


@pytest.mark.parametrize("l,u", [(1, 2), (2, 3), (Fr(1, 2), 1), (3, 4), (1, 3), (Fr(3, 2), 2)])
def test_until_bound_is_reached_and_needed(l, u):
    l, u = Fr(l), Fr(u)
    word, pending = until_bound_word(l, u)
    k = until_groups(Interval(l, u))
    assert pending == k == 2 * math.ceil(l / (u - l)) + 1
    for lc in (True, False):
        for uc in (True, False):
            text = f"G (p -> F{'[' if lc else '('}{l},{u}{']' if uc else ')'} q)"
            formula = parse(text)
            assert evaluate(formula, word), text
            assert compile_tba(formula).accepts(word), text
            assert not compile_tba(formula, _max_groups=k - 1).accepts(word), text


def release_bound_word(l: Fr, u: Fr) -> tuple[LassoWord, int]:
    """p at 0, d+ε, 2(d+ε), ...: windows that do not touch, all alive at the last one; q everywhere."""
    d = u - l
    eps = d / 100
    times = []
    t = Fr(0)
    while t < u:
        times.append(t)
        t += d + eps
    entries = [(t, ["p", "q"]) for t in times]
    return W(entries, [(times[-1] + u + 1, ["q"])], 1), len(times)


@pytest.mark.parametrize("l,u", [(1, 2), (1, 3), (3, 4), (Fr(1, 2), 2), (2, 3)])
def test_release_bound_is_reached_and_needed(l, u):
    l, u = Fr(l), Fr(u)
    word, windows = release_bound_word(l, u)
    k = release_groups(Interval(l, u))
    assert windows == k
    for text in [f"G (p -> G[{l},{u}] q)", f"G (p -> G({l},{u}) q)"]:
        formula = parse(text)
        assert evaluate(formula, word)
        assert compile_tba(formula).accepts(word)
        if k > 1:
            assert not compile_tba(formula, _max_groups=k - 1).accepts(word)


# -- reductions, API, errors --------------------------------------------------------------------------

def test_reductions_keep_the_language():
    import random

    from tests.support.generate import random_formula, random_lasso_word

    rng = random.Random(11)
    for _ in range(40):
        f = random_formula(rng, ("p", "q"), 2)
        full, reduced = compile_tba(f, reduce=False), compile_tba(f)
        assert len(reduced.locations) <= len(full.locations)
        for _ in range(5):
            w = random_lasso_word(rng, ("p", "q"))
            assert full.accepts(w) == reduced.accepts(w) == evaluate(f, w), (str(f), w.to_json())


def test_no_dead_locations():
    """Every location lies on a path from the initial location to an accepting cycle."""
    for text in ["F[1,2] green", "G (p -> F[1,2] q)", "G F p && F[0,1] !p", "p U[1,2] (q R[0,1] r)"]:
        tba = compile_tba(parse(text))
        succ = {q: {e.target for e in tba.edges if e.source == q} for q in tba.locations}
        for q in tba.locations:
            seen, stack = {q}, [q]
            while stack:
                for t in succ[stack.pop()]:
                    if t not in seen:
                        seen.add(t)
                        stack.append(t)
            assert any(t in succ[t] or any(t in succ[s] for s in succ[t]) or succ[t] & seen for t in seen), (text, q)


def test_public_api_and_text_input():
    assert mitlkit.compile_tba is compile_tba
    assert mitlkit.TimedBuchiAutomaton is TimedBuchiAutomaton
    a, b = compile_tba("F[1,2] green"), compile_tba(parse("F[1,2] green"))
    assert a == b and a.meta and dict(a.meta)["formula"] == "F[1,2] green"
    with pytest.raises(MitlkitError):
        compile_tba(42)  # type: ignore[arg-type]


def test_budget_is_a_clear_error():
    with pytest.raises(CompileBudgetExceeded) as e:
        compile_tba(parse("G (p -> F[5/2,3] q)"), max_locations=10)
    assert isinstance(e.value, MitlkitError) and "10 locations" in str(e.value)


def test_prepare_folds_constants_exactly():
    assert str(prepare(parse("false U[0,1] p"))) == "p"
    assert str(prepare(parse("false U(0,1] p"))) == "false"
    assert str(prepare(parse("true R[0,1] p"))) == "p"
    assert str(prepare(parse("true R(1,2] p"))) == "true"
    assert str(prepare(parse("G[1,2] (q <-> q) && (r -> r) && F[0,3] (p || !p)"))) == "true"
    assert str(prepare(parse("(p U q) && !(p U q)"))) == "false"
    assert str(prepare(parse("F[2,inf) true"))) == "true"
    assert str(prepare(parse("F[1,2] true"))) == "true U[1,2] true"  # needs a position 1 to 2 later
