"""The paper's formulas through the compiler (paper Example ex:example_1, Fig. TBA_example, the WTS
example and Simulation Example 2).

`F[c1,c2] green` comes out as the paper's TBA: edge-labelled, 2 locations and 1 clock (the paper's
rejecting sink q2 is pruned as dead); in the paper's location-labelled form, 3 locations and 1 clock.
docs/compiler.md ("The paper's example") maps the locations one by one.
"""
from __future__ import annotations

from fractions import Fraction as Fr

import pytest

from mitlkit.automata.compile import compile_tba
from mitlkit.automata.tba import ClockConstraint as C
from mitlkit.automata.tba import Edge, TimedBuchiAutomaton
from mitlkit.logic.parser import parse
from mitlkit.logic.semantics import evaluate
from mitlkit.logic.words import LassoWord

W = LassoWord.periodic

# The paper's WTS example (Fig. 1) runs, as in tests/logic/test_semantics.py
R1 = W([], [(0, ["green"]), (1, [])], 3)
R2 = W([], [(0, ["green"]), (1, []), ("5/2", []), (3, [])], 5)

#: Simulation Example 2, Scenario 1, and the WTS example's goals
PAPER_FORMULAS = ["F[0.2,1.0] green", "F[0.1,1.0] orange", "F[0.5,1.5] black", "F[0.3,2.3] gray",
                  "F[0,6] yellow", "F[3,10] red", "F[3,9] blue", "F[2,5] green"]


def edge_set(tba: TimedBuchiAutomaton) -> set[tuple]:
    return {(e.source, e.target, e.letter_guard_text(), tuple(str(c) for c in e.constraints), tuple(sorted(e.resets)))
            for e in tba.edges}


def bound(q) -> str:
    return str(C("c", "<=", Fr(q))).split(" ")[-1]


def test_paper_example_f_c1_c2_green():
    """Paper Example ex:example_1: F[c1,c2] green. Edge-labelled, after pruning the rejecting sink:
    q0 = "green still owed" (loop while c <= c2), q1 = "done"; one clock, never reset."""
    for c1, c2 in [(1, 2), (Fr(1, 5), 1), (Fr(1, 10), 1), (Fr(1, 2), Fr(3, 2)), (Fr(3, 10), Fr(23, 10))]:
        tba = compile_tba(parse(f"F[{c1},{c2}] green"))
        assert tba.locations == ("q0", "q1") and tba.initial == {"q0"} and tba.clocks == ("c",)
        assert tba.acceptance == ()  # safety: time divergence forces leaving q0 (guard c <= c2)
        b1, b2 = str(C("c", "<=", c1)).split(" ")[-1], str(C("c", "<=", c2)).split(" ")[-1]
        assert edge_set(tba) == {
            ("q0", "q0", "true", (f"c <= {b2}",), ()),
            ("q0", "q1", "green", (f"c <= {b2}", f"c >= {b1}"), ()),
            ("q1", "q1", "true", (), ()),
        }


def test_paper_example_location_labelled_form():
    """The paper's location-labelled form of F[c1,c2] green: 3 locations, 1 clock.

    (q0, true) is the paper's q0 (label ∅, loop c <= c2); (q1, green) is the paper's q1 (label
    {green}, entered when c1 <= c <= c2); (q1, true) is where the paper's q1 self-loop goes. The
    paper keeps the label {green} there, which read literally would demand green forever after;
    our third location has label ∅ (true). The paper's q2 is a rejecting sink: no accepting run
    visits it, and dead locations are pruned (docs/compiler.md, "The paper's example").
    """
    tba = compile_tba(parse("F[1,2] green"))
    ll = tba.to_location_labelled()
    assert len(ll.locations) == 3 and ll.clocks == ("c",)
    labels = {q: (set(p), set(n)) for q, p, n in ll.labels}
    origins = dict(ll.origins)
    green = [q for q in ll.locations if labels[q] == ({"green"}, set())]
    free = [q for q in ll.locations if labels[q] == (set(), set())]
    assert len(green) == 1 and len(free) == 2
    (q1,) = green
    (q0,) = ll.initial
    assert labels[q0] == (set(), set()) and origins[q0] == "q0" and origins[q1] == "q1"
    (after,) = [q for q in free if q != q0]
    got = {(e.source, e.target, tuple(str(c) for c in e.constraints), tuple(e.resets)) for e in ll.edges}
    assert got == {
        (q0, q0, ("c <= 2",), ()),
        (q0, q1, ("c <= 2", "c >= 1"), ()),
        (q1, after, (), ()),
        (after, after, (), ()),
    }
    # the paper's automaton read literally (q1 labelled {green} on its own loop) is stricter:
    paper = TimedBuchiAutomaton(
        ("i", "q0", "q1", "q2"), frozenset({"i"}), ("c",),
        (Edge("i", "q0"), Edge("q0", "q0", constraints=(C("c", "<=", 2),)),
         Edge("q0", "q1", positive={"green"}, constraints=(C("c", ">=", 1), C("c", "<=", 2)), resets={"c"}),
         Edge("q0", "q2", constraints=(C("c", "<", 1),), resets={"c"}),
         Edge("q0", "q2", constraints=(C("c", ">", 2),), resets={"c"}),
         Edge("q1", "q1", positive={"green"}, resets={"c"}), Edge("q2", "q2", resets={"c"})),
        frozenset({"green"}), (frozenset({"q1"}),))
    once = W([(0, []), (Fr(3, 2), ["green"])], [(2, [])], 1)
    always = W([(0, []), (Fr(3, 2), ["green"])], [(2, ["green"])], 1)
    f = parse("F[1,2] green")
    assert evaluate(f, once) and evaluate(f, always)
    assert ll.accepts(once) and ll.accepts(always) and tba.accepts(once)
    assert paper.accepts(always) and not paper.accepts(once)


@pytest.mark.parametrize("text", PAPER_FORMULAS)
def test_paper_formulas_are_the_paper_tba(text):
    """Every F[c1,c2] p of the paper: q0 loops while c <= c2, moves to q1 on p when c1 <= c <= c2."""
    f = parse(text)
    iv, prop = f.interval, sorted(f.atoms())[0]
    tba = compile_tba(f)
    lo = () if iv.lo == 0 else (f"c >= {bound(iv.lo)}",)
    assert tba.locations == ("q0", "q1") and tba.clocks == ("c",) and tba.acceptance == ()
    assert edge_set(tba) == {
        ("q0", "q0", "true", (f"c <= {bound(iv.hi)}",), ()),
        ("q0", "q1", prop, (f"c <= {bound(iv.hi)}",) + lo, ()),
        ("q1", "q1", "true", (), ()),
    }
    ll = tba.to_location_labelled()
    assert len(ll.locations) == 3 and ll.clocks == ("c",)


def test_paper_wts_runs():
    """r1 ⊨ F[2,5] green (green at 3.0), r2 ⊭ G[0,5] green (green only at 0.0 and 5.0)."""
    assert compile_tba(parse("F[2,5] green")).accepts(R1)
    assert not compile_tba(parse("G[0,5] green")).accepts(R2)
    assert not compile_tba(parse("G[0,5] green")).accepts(R1)
    assert compile_tba(parse("F[2,5] green")).accepts(R2)
    assert not compile_tba(parse("F[2,5) green")).accepts(R2)


@pytest.mark.parametrize("text", [
    "F[3,4] green", "F(3,4] green", "F[2,3) green", "F[2,3] green", "F(2,3) green", "F(0,3) green",
    "F(0,3] green", "F[0,1) green", "F(1,inf) green", "G(0,3) !green", "G(0,3] !green", "X[1,2] !green",
    "X(1,2] !green", "X[0,1) !green", "X X[2,2.5] green", "X X(2,2.5] green", "G F[0,3] green",
    "G F[0,2] green", "G F[0,2) green", "G F(2,3] green", "G F[2,3] green", "F G green", "G F green",
    "!green U[0,1] green", "green U[1,2] !green", "green U(1,2] !green", "green R !green",
    "false R[0,1) green", "false R[0,1] green",
])
def test_boundaries_on_r1_and_r2(text):
    f = parse(text)
    tba = compile_tba(f)
    for w in (R1, R2):
        assert tba.accepts(w) == evaluate(f, w), (text, w.to_json())
