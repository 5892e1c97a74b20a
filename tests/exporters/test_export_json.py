"""JSON export round-trips exactly (hypothesis) and its loaders name the offending key."""
from __future__ import annotations

import json
from fractions import Fraction

import pytest
from hypothesis import given, settings, strategies as st

from mitlkit.automata.tba import OPS, ClockConstraint as C, Edge, TimedBuchiAutomaton
from mitlkit.errors import InputError
from mitlkit.exporters import export_text
from mitlkit.exporters.json import dump, load, load_tba, load_wts
from mitlkit.systems.wts import WTS, Transition

NAMES = st.sampled_from(["q0", "q1", "q 2", "ü", "a|b,c=1/2"])
RATIONALS = st.builds(Fraction, st.integers(0, 12), st.sampled_from([1, 2, 3, 7]))


@st.composite
def tbas(draw) -> TimedBuchiAutomaton:
    locs = draw(st.lists(NAMES, min_size=1, max_size=4, unique=True))
    clocks = draw(st.lists(st.sampled_from(["x", "y", "z"]), max_size=3, unique=True))
    ap = draw(st.frozensets(st.sampled_from(["p", "q", "green"]), max_size=3))
    edges = []
    for _ in range(draw(st.integers(0, 6))):
        pos = draw(st.frozensets(st.sampled_from(sorted(ap)), max_size=2)) if ap else frozenset()
        neg = draw(st.frozensets(st.sampled_from(sorted(ap - pos)), max_size=2)) if ap - pos else frozenset()
        cons = tuple(C(draw(st.sampled_from(clocks)), draw(st.sampled_from(OPS)), draw(RATIONALS))
                     for _ in range(draw(st.integers(0, 2)))) if clocks else ()
        resets = draw(st.frozensets(st.sampled_from(clocks), max_size=2)) if clocks else frozenset()
        edges.append(Edge(draw(st.sampled_from(locs)), draw(st.sampled_from(locs)), pos, neg, cons, resets))
    initial = draw(st.frozensets(st.sampled_from(locs), min_size=1))
    acceptance = tuple(draw(st.lists(st.frozensets(st.sampled_from(locs)), max_size=3)))
    invariants = {}
    if clocks:
        for q in draw(st.lists(st.sampled_from(locs), max_size=2, unique=True)):
            invariants[q] = (C(draw(st.sampled_from(clocks)), draw(st.sampled_from(["<", "<="])), draw(RATIONALS)),)
    meta = tuple(draw(st.dictionaries(st.sampled_from(["formula", "origin"]), st.text(max_size=5))).items())
    return TimedBuchiAutomaton(tuple(locs), initial, tuple(clocks), tuple(edges), ap, acceptance,
                               tuple(invariants.items()), draw(st.sampled_from(["A", "F[2,5] green"])), meta)


@st.composite
def wtss(draw) -> WTS:
    states = draw(st.lists(NAMES, min_size=1, max_size=4, unique=True))
    ap = draw(st.frozensets(st.sampled_from(["p", "q"]), max_size=2))
    trans = [Transition(s, draw(st.sampled_from(states)), draw(RATIONALS.filter(lambda w: w > 0)),
                        draw(st.one_of(st.none(), st.sampled_from(["go", '["s0", "s1"]']))))
             for s in states]
    trans += [Transition(draw(st.sampled_from(states)), draw(st.sampled_from(states)), draw(RATIONALS.filter(lambda w: w > 0)))
              for _ in range(draw(st.integers(0, 3)))]
    labels = tuple((s, draw(st.frozensets(st.sampled_from(sorted(ap)), max_size=2)) if ap else frozenset()) for s in states)
    return WTS(tuple(states), draw(st.frozensets(st.sampled_from(states), min_size=1)), ap, labels, tuple(trans),
               draw(st.sampled_from(["T", "paper fig 1"])))


@pytest.mark.slow
@settings(max_examples=150, deadline=None)
@given(tbas())
def test_tba_round_trip(a):
    text = export_text(a, "json")
    back = load_tba(json.loads(text))
    assert back == a and back.meta == a.meta
    assert load(dump(a)) == a


@pytest.mark.slow
@settings(max_examples=150, deadline=None)
@given(wtss())
def test_wts_round_trip(t):
    back = load_wts(json.loads(export_text(t, "json")))
    assert back == t
    assert load(dump(t)) == t


def test_rationals_are_exact_strings():
    a = TimedBuchiAutomaton(("q",), {"q"}, ("x",), (Edge("q", "q", constraints=(C("x", "<", Fraction(7, 3)),)),), name="A")
    doc = dump(a)
    assert doc["edges"][0]["constraints"] == [{"clock": "x", "op": "<", "bound": "7/3"}]
    t = WTS(("s",), {"s"}, set(), (), (Transition("s", "s", Fraction(1, 3)),))
    assert dump(t)["transitions"][0]["weight"] == "1/3"


GOOD = {"kind": "tba", "locations": ["q0", "q1"], "initial": ["q0"], "clocks": ["x"], "ap": ["p"],
        "acceptance": [["q1"]], "invariants": {"q1": [{"clock": "x", "op": "<=", "bound": 2}]},
        "edges": [{"source": "q0", "target": "q1", "positive": ["p"], "constraints": [{"clock": "x", "op": ">=", "bound": "1/2"}], "resets": ["x"]}]}


def _bad(path, value):
    doc = json.loads(json.dumps(GOOD))
    *keys, last = path
    node = doc
    for k in keys:
        node = node[k]
    if value is KeyError:
        del node[last]
    else:
        node[last] = value
    return doc


@pytest.mark.parametrize("path,value,where", [
    (("locations",), KeyError, "tba.locations"),
    (("locations",), "q0", "tba.locations"),
    (("edges", 0, "constraints", 0, "op"), "=<", "tba.edges[0].constraints[0].op"),
    (("edges", 0, "constraints", 0, "bound"), "one", "tba.edges[0].constraints[0].bound"),
    (("edges", 0, "constraints", 0, "bound"), -1, "tba.edges[0].constraints[0].bound"),
    (("edges", 0, "target"), 3, "tba.edges[0].target"),
    (("edges", 0, "negative"), ["p"], "tba.edges[0].negative"),
    (("invariants", "q1", 0, "op"), ">", "tba.invariants.q1[0].op"),
    (("acceptance",), {"q1": 1}, "tba.acceptance"),
    (("kind",), "wts", "tba.kind"),
    (("edges", 0, "source"), "nowhere", "tba"),
])
def test_bad_tba_documents_name_the_key(path, value, where):
    assert load_tba(GOOD).locations == ("q0", "q1")
    with pytest.raises(InputError) as err:
        load_tba(_bad(path, value))
    assert err.value.where == where


def test_bad_wts_documents_name_the_key():
    doc = dump(WTS(("s",), {"s"}, set(), (), (Transition("s", "s", Fraction(1)),)))
    doc["transitions"][0]["weight"] = 0
    with pytest.raises(InputError) as err:
        load_wts(doc)
    assert err.value.where == "wts.transitions[0].weight"
    with pytest.raises(InputError) as err:
        load({"kind": "lasso"})
    assert err.value.where == "document.kind"
