"""The network of components (mitlkit/automata/network.py, docs/compiler.md §13): sizes linear in
the formula, exact acceptance on the fly, the exports (TChecker gives the same verdicts on the
network and on the flat TBA), and `mitlkit compile`'s network and flat outputs and budgets."""
from __future__ import annotations

import json
import random

import pytest

from mitlkit.automata.compile import compile_tba
from mitlkit.automata.network import Network, compile_network
from mitlkit.automata.network_acceptance import independent_parts
from mitlkit.cli import main
from mitlkit.errors import MitlkitError
from mitlkit.exporters.components import export
from mitlkit.logic.parser import parse
from mitlkit.logic.semantics import evaluate
from tests.support.generate import random_lasso_word
from tests.exporters.test_tchecker import BIN, SAT, UNSAT, TChecker

DEPTH4 = "((((F[2,inf) q) U[8,inf) (F[3,6] q))) U[0,7] (G(6,8] (G(5,7) p)))"


def responses(k: int) -> str:
    return " && ".join(f"G (p{i} -> F[0,2] q{i})" for i in range(1, k + 1))


@pytest.mark.parametrize("k", [1, 2, 5, 20])
def test_response_conjunctions_grow_linearly(k):
    s = compile_network(responses(k)).stats()
    # per conjunct: the G component (1 location) and the F[0,2] component (owed / not owed)
    assert (s["components"], s["locations"], s["clocks"], s["bits"]) == (2 * k, 3 * k, k, k)
    if k <= 2:  # the flat product is the product of the factors
        assert compile_tba(responses(k)).stats()["locations"] == 2 ** k


def test_the_depth_four_formula_is_a_small_network():
    net = compile_network(DEPTH4)
    s = net.stats()
    assert s["components"] == 6 and s["locations"] < 100 and s["acceptance_sets"] == 2
    rng = random.Random(4)
    f = parse(DEPTH4)
    verdicts = set()
    for _ in range(12):
        w = random_lasso_word(rng, ("p", "q"))
        expected = evaluate(f, w)
        assert net.accepts(w) == expected, w.to_json()
        verdicts.add(expected)
    assert verdicts == {True, False}


def test_bits_and_components():
    net = compile_network("p || F[0,1] q")
    names = [c.name for c in net.components]
    assert names[0] == "P0" and len(names) == 2  # position 0 demands the disjunction
    assert dict(net.owner) == {"o_U1": "U1"} and [b for b, _ in net.bits] == ["o_U1"]
    assert compile_network("F[0,1] q").bits == ()  # raised only at position 0: no bit
    # a proposition named like a bit: the bit is renamed
    assert [b for b, _ in compile_network("o_U1 || F[0,1] q").bits] == ["_o_U1"]
    unsat = compile_network("p && !p")
    assert unsat.stats()["edges"] == 0 and not unsat.accepts(random_lasso_word(random.Random(0)))


def test_independent_parts_split_on_bits():
    # conjuncts sharing a proposition but no bit are still independent on a fixed word
    net = compile_network(responses(3) + " && G (p1 -> F[1,2] r)")
    assert sorted(len(p.components) for p in independent_parts(net)) == [2, 2, 2, 2]
    net = compile_network("G (p -> F[0,2] q) && F[0,1] (p || G[0,1] q)")
    assert sorted(len(p.components) for p in independent_parts(net)) == [2, 2]


def test_a_network_validates_bit_owners():
    net = compile_network("G (p -> F[0,2] q)")
    with pytest.raises(MitlkitError, match="after its owner"):
        Network(net.formula, net.nnf, tuple(reversed(net.components)), net.bits, net.owner, net.ap)
    with pytest.raises(MitlkitError, match="one owner"):
        Network(net.formula, net.nnf, net.components, net.bits, (), net.ap)


@pytest.mark.parametrize("fmt", ["tchecker", "uppaal", "dot", "json"])
def test_compile_writes_the_network_by_default_and_the_flat_tba_with_flat(tmp_path, capsys, fmt):
    from mitlkit.exporters import export_text

    text = "G (p -> F[1,2] q)"
    assert main(["compile", text, "--to", fmt]) == 0
    assert capsys.readouterr().out == export(compile_network(parse(text)), fmt)
    assert main(["compile", text, "--to", fmt, "--flat"]) == 0
    assert capsys.readouterr().out == export_text(compile_tba(parse(text)), fmt)
    if fmt == "json":
        doc = json.loads(export(compile_network(parse(text)), fmt))
        assert doc["kind"] == "tba_network" and [b["owner"] for b in doc["bits"]] == ["U1"]


def test_compile_budgets_exit_2_naming_the_budget(capsys):
    assert main(["compile", responses(6), "--max-locations", "10"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "budget of 10 locations" in err and "without --flat" in err
    assert main(["compile", "G F[1000000,1000001] p"]) == 2
    assert "2000001 groups" in capsys.readouterr().err
    assert main(["compile", "G F[1000000,1000001] p", "--to", "json"]) == 2  # the network has the same group count
    capsys.readouterr()
    assert main(["compile", "F p", "--flat"]) == 2
    assert "--flat" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(["compile", "F p", "--max-seconds", "0"])
    assert main(["compile", "F[1000000,1000001] p", "--to", "tchecker", "--stats"]) == 0
    assert "components: 1" in capsys.readouterr().err


# -- TChecker: the same verdicts on the network and on the flat TBA --------------------------------

@pytest.fixture(scope="module")
def tck(tmp_path_factory):
    if BIN is None:
        pytest.skip("TChecker not found: set MITLKIT_TCHECKER_BIN or put it in ../shared/bin")
    return TChecker(tmp_path_factory.mktemp("tchecker_network"))


@pytest.mark.parametrize("text,expected", [(t, True) for t in SAT[:18]] + [(t, False) for t in UNSAT[:18]])
def test_tchecker_verdicts_on_network_and_flat_exports(tck, text, expected):
    f = parse(text)
    network_text = export(compile_network(f), "tchecker")
    tck.syntax(network_text)
    assert tck.cycle(network_text) == expected
    from mitlkit.exporters import export_text

    assert tck.cycle(export_text(compile_tba(f), "tchecker")) == expected
