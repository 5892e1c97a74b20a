"""Sizes that follow from the constants (mitlkit/automata/compile/sizes.py): a subformula raised at
most once needs one group whatever its interval, and a group count beyond the location budget is
refused before any exploration; the time budget stops a compilation (docs/compiler.md §12)."""
from __future__ import annotations

from fractions import Fraction as Fr

import pytest

from mitlkit.automata.compile import compile_tba, prepare
from mitlkit.automata.compile.sizes import raised_once
from mitlkit.errors import CompileBudgetExceeded, CompileTimeExceeded
from mitlkit.logic.ast import Temporal
from mitlkit.logic.parser import parse
from mitlkit.logic.semantics import evaluate
from mitlkit.logic.words import LassoWord

BIG = 10 ** 12 - 20  # near MAX_MAGNITUDE, the largest interval end a formula may have


def _once(text: str) -> set[str]:
    nnf = prepare(parse(text))
    temporal = sorted((g for g in nnf.subformulas() if isinstance(g, Temporal)), key=lambda g: -len(str(g)))
    return {str(g) for g in raised_once(temporal)}


def test_raised_once_follows_the_arguments_demanded_once():
    assert _once("F[1,2] (p U[3,4] q)") == {str(prepare(parse("F[1,2] (p U[3,4] q)"))), "p U[3,4] q"}
    assert "true U[1,2] p" not in _once("G F[1,2] p")             # raised at every position
    assert "true U[1,2] q" not in _once("(F[1,2] q) U[0,5] r")   # φ1 of U: demanded while pending
    assert "true U[1,2] q" in _once("r U[0,5] (F[1,2] q)")      # φ2 of U: one witness
    assert "true U[1,2] q" in _once("X[0,1] F[1,2] q")
    assert "true U[1,2] q" not in _once("(F[1,2] q) U[0,5] (F[1,2] q)")  # the same formula in both roles
    assert "true U[1,2] q" in _once("(F[1,2] q) R[0,5] r")       # φ1 of R: one release
    assert "true U[1,2] q" not in _once("r R[0,5] (F[1,2] q)")


@pytest.mark.parametrize("lo", [10 ** 6, BIG])
def test_a_top_level_eventually_needs_one_clock_whatever_its_interval(lo):
    f = parse(f"F[{lo},{lo + 1}] p")
    tba = compile_tba(f)
    assert tba.stats()["locations"] == 2 and len(tba.clocks) == 1
    for times, expected in ([(0, []), (lo, ["p"])], True), ([(0, []), (lo + 2, ["p"])], False), \
                           ([(0, []), (Fr(2 * lo + 1, 2), ["p"])], True), ([(0, ["p"]), (lo - 1, ["p"])], False):
        w = LassoWord.periodic(times, [(lo + 10, [])], lo)  # a long loop: few iterations reach the cap
        assert evaluate(f, w) == expected
        assert tba.accepts(w) == expected


def test_a_nested_huge_group_count_is_refused_before_any_work():
    with pytest.raises(CompileBudgetExceeded) as e:
        compile_tba(parse("G F[1000000,1000001] p"))
    assert "2000001 groups" in str(e.value) and "200000 locations" in str(e.value)
    assert e.value.limit == 200_000 and e.value.stats == {"groups": 2_000_001}
    with pytest.raises(CompileBudgetExceeded, match="needs 41 windows"):
        compile_tba(parse("G (p -> G[40,41] q)"), max_locations=40)


def test_the_time_budget_stops_a_long_compilation():
    text = " && ".join(f"G (p{i} -> F[0,2] (q{i} || q{i + 1}))" for i in range(8))
    with pytest.raises(CompileTimeExceeded) as e:
        compile_tba(parse(text), max_seconds=0.0)
    assert "budget of 0 s" in str(e.value) and e.value.budget == "seconds"
    assert "network" in str(e.value)


@pytest.mark.slow
def test_deep_and_long_formulas_stay_within_the_budgets():
    from mitlkit.automata.compile.skeletons import Skeletons
    from mitlkit.automata.network import compile_network

    big = parse("F[0,1] (" + " && ".join(f"p{i}" for i in range(3000)) + ")")
    net = compile_network(big)
    assert net.stats()["components"] == 1
    assert max(len(e.positive) for e in net.components[0].edges) == 3000
    deep = parse("F " * 3000 + "p")  # no RecursionError: every pass is iterative; the time budget stops it
    with pytest.raises(CompileTimeExceeded):
        compile_network(deep, max_seconds=0.2)
    with pytest.raises(CompileTimeExceeded):
        compile_tba(deep, max_seconds=0.2)
    wide = prepare(parse(" && ".join(f"(p{i} || q{i})" for i in range(4))))
    assert len(Skeletons().of(wide)) == 16
    with pytest.raises(CompileBudgetExceeded, match="more than 8 terms in disjunctive normal form"):
        Skeletons(max_terms=8).of(wide)


def test_compile_tba_has_a_default_time_budget(monkeypatch):
    """From Python, without `max_seconds`, the compile stops after `MAX_SECONDS` of wall time, naming
    the budget and suggesting the network; `max_seconds=None` lifts it. The wall clock is faked:
    every reading is 1 s after the previous one."""
    import itertools

    from mitlkit.automata.compile import MAX_LOCATIONS, MAX_SECONDS
    from mitlkit.automata.compile import effort as effort_module

    assert (MAX_SECONDS, MAX_LOCATIONS) == (20.0, 200_000)
    ticks, base = itertools.count(), effort_module.time.perf_counter()  # the start is read unpatched
    monkeypatch.setattr(effort_module.time, "perf_counter", lambda: base + next(ticks))
    text = " && ".join(f"G (p{i} -> F[0,2] (q{i} || q{i + 1}))" for i in range(5))  # one product: > 20 ticks
    with pytest.raises(CompileTimeExceeded) as e:
        compile_tba(parse(text))
    assert "budget of 20 s" in str(e.value) and "compile_network" in str(e.value) and e.value.limit == 20.0
    assert compile_tba(parse(text), max_seconds=None).stats()["locations"] > 20
