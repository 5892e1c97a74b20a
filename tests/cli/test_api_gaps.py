"""The notebook user's API: top-level names, keyword/dict construction, plan fields, find_run's default."""
from __future__ import annotations

from fractions import Fraction

import numpy as np
import pytest

import mitlkit
from mitlkit.automata.network import Network
from mitlkit.datafiles import tomllib
from mitlkit.errors import InputError
from mitlkit.systems.emptiness import search, to_automaton
from mitlkit.systems.product import BuchiWTS
from tests.support.paths import EXAMPLES


def test_transition_and_keyword_construction_of_a_wts():
    t = mitlkit.WTS(states=["a", "b"], initial=["a"], ap=["p"], labels={"b": ["p"]},
                    transitions=[("a", "b", 1), mitlkit.Transition("b", "b", "1/2"),
                                 {"source": "a", "target": "a", "weight": 2, "action": "wait"}])
    assert t.successors("a") == ((None, "b", Fraction(1)), ("wait", "a", Fraction(2)))
    assert t.label("b") == {"p"} and t.label("a") == frozenset()
    assert mitlkit.WTS.from_dict(t.to_json()) == t
    with pytest.raises(InputError) as e:
        mitlkit.WTS(states=["a"], initial=["a"], ap=[], labels={}, transitions=[("a",)])
    assert e.value.where == "transitions[0]"


def test_scenario_from_dict_is_the_loader():
    d = tomllib.loads((EXAMPLES / "tiny.toml").read_text())
    path = EXAMPLES / "tiny.toml"
    assert mitlkit.Scenario.from_dict(d, source=str(path), name="tiny") == mitlkit.load_scenario(path)
    d["v_max"] = "8"
    with pytest.raises(InputError, match="v_max"):
        mitlkit.Scenario.from_dict(d)


def test_plan_joint_cells_is_a_field_and_cell_centres_are_at_hand():
    sc = mitlkit.load_scenario(EXAMPLES / "tiny.toml")
    p = mitlkit.plan(sc)
    assert p.joint_cells == tuple(zip(*(a.cells for a in p.agents)))
    ab = p.source[0]
    assert np.array_equal(ab.cell_centres, ab.cells.centres) and ab.cell_centres.shape == (len(ab.cells), 2)


def test_find_run_uses_the_network_by_default_as_the_cli_does():
    wts = mitlkit.WTS.load(EXAMPLES / "wts_example.json")
    run = mitlkit.find_run(wts, "F[2,5] green && G F green")
    net, _ = to_automaton(mitlkit.parse("F[2,5] green && G F green"), network=True)
    assert isinstance(net, Network) and run.automata == (net.name,)
    expected = search(BuchiWTS(wts, net), formulas=[mitlkit.parse("F[2,5] green && G F green")]).run
    assert run.states == expected.states and run.times == expected.times
    flat = mitlkit.find_run(wts, "F[2,5] green && G F green", network=False)
    assert flat is not None and ";" not in flat.locations[0][0]


def test_witness_columns_name_the_components_and_their_locations(capsys):
    from mitlkit.cli import main

    assert main(["check", "--wts", str(EXAMPLES / "wts_example.json"), "F[2,5] green && G F green", "--witness"]) == 0
    out = capsys.readouterr().out
    assert "[R1=q0 U1=q0 U2=q0]" in out
    assert "U1 watches true U green: q0 = no pending group, q1 = groups in slots 0" in out
