"""The Büchi WTS of a WTS and a formula's network of components (`BuchiWTS` with a `Network`).

Differential: on random small WTSs and random formulas the network product's verdict equals the
flat product's, and every network witness is a run of the WTS whose word satisfies the formula by
the reference semantics. A formula whose flat TBA exceeds the compile budget is decided through
the network, satisfiable and unsatisfiable.
"""
from __future__ import annotations

import json
import random
from fractions import Fraction as F
from pathlib import Path

import pytest

from mitlkit.automata.compile import compile_tba
from mitlkit.automata.network import compile_network
from mitlkit.cli import main
from mitlkit.errors import CompileBudgetExceeded, CompileTimeExceeded, InputError
from mitlkit.logic.parser import parse
from mitlkit.logic.semantics import evaluate
from mitlkit.systems.emptiness import find_run, search_network
from mitlkit.systems.wts import WTS, Transition

from tests.support.generate import random_formula
from tests.support.runs import is_run_of, random_wts

EXAMPLE = str(Path(__file__).resolve().parents[2] / "examples" / "wts_example.json")


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(8))
def test_network_product_agrees_with_the_flat_product(seed):
    rng = random.Random(seed)
    sat = beyond = 0
    for _ in range(25):
        formula = random_formula(rng, ("p", "q"), rng.randint(1, 3))
        ts = random_wts(rng)
        net = find_run(ts, formula, network=True, strategy=rng.choice(("first", "fewest_steps", "least_time")))
        if net is not None:
            sat += 1
            assert is_run_of(ts, net)
            assert evaluate(formula, net.word)
        try:  # the flat compile has a tail (56 s for one of these 200 formulas): bounded by locations,
            flat = find_run(ts, compile_tba(formula, max_locations=400, max_seconds=None))  # not the clock
        except CompileBudgetExceeded:
            beyond += 1  # the network's witness, if any, was re-checked above
            continue
        assert (flat is None) == (net is None), (str(formula), ts)
    assert 0 < sat < 25 and beyond <= 2  # both verdicts were exercised; the flat tail is rare


def _responses(k: int) -> str:
    return " && ".join(f"G (p{i} -> F[1,3] q{i})" for i in range(k)) + " && G F p0"


def _response_wts(k: int) -> WTS:
    ap = frozenset({f"p{i}" for i in range(k)} | {f"q{i}" for i in range(k)})
    return WTS(("a", "b"), frozenset({"a"}), ap,
               (("a", frozenset(f"p{i}" for i in range(k))), ("b", frozenset(f"q{i}" for i in range(k)))),
               (Transition("a", "b", F(2)), Transition("b", "a", F(1)), Transition("a", "a", F(1))))


def test_formula_beyond_the_flat_budget_is_checked_through_the_network():
    formula = parse(_responses(4))
    with pytest.raises(CompileTimeExceeded):
        compile_tba(formula, max_seconds=0.5)
    ts = _response_wts(4)
    run = find_run(ts, formula, network=True)
    assert run is not None and evaluate(formula, run.word) and is_run_of(ts, run)
    # a (all p_i) must see b (all q_i) 1 to 3 time units later: with a → b taking 4 no run does
    blocked = WTS(ts.states, ts.initial, ts.ap, ts.labels,
                  (Transition("a", "b", F(4)), Transition("b", "a", F(1)), Transition("a", "a", F(1))))
    found, _ = search_network(blocked, formula)
    assert found.run is None and found.stats.complete


def test_proposition_named_like_a_bit_is_hidden_from_the_components():
    net = compile_network("F[0,2] (q U p)")
    bit = net.bits[0][0]
    ts = WTS(("a",), frozenset({"a"}), frozenset({bit}), (("a", frozenset({bit})),), (Transition("a", "a", F(1)),))
    assert find_run(ts, "F[0,2] (q U p)", network=True) is None
    assert find_run(ts, "F[0,2] (q U p)") is None


def test_network_option_takes_several_formulas_and_subset_letters():
    ts = _response_wts(1)
    assert find_run(ts, ["F p0", "F q0"], network=True) is not None
    assert find_run(ts, ["G p0", "F q0"], network=True) is None
    assert find_run(ts, "G !p0", network=True) is None
    assert find_run(ts, "G !p0", network=True, subset_letters=True) is not None
    with pytest.raises(InputError):
        find_run(ts, [], network=True)


@pytest.mark.parametrize("formula", ["F[2,5] green", "G[0,5] green", "G F green && G (green -> F[1,3] !green)"])
def test_check_cli_network_and_flat_agree(capsys, formula):
    verdicts = []
    for extra in ([], ["--flat"]):
        code = main(["check", "--wts", EXAMPLE, formula, "--json", *extra])
        obj = json.loads(capsys.readouterr().out)
        verdicts.append((code, obj["satisfiable"]))
    assert verdicts[0] == verdicts[1]
