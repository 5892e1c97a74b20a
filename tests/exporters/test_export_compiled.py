"""Automata from the compiler (`mitlkit.automata.compile.compile_tba`) in every format, and explicit
Büchi WTSs of compiled automata (the semantic comparison of WTS ⊗ A networks with the Büchi WTS for
compiled automata is in test_export_semantics.py, next to its interpreter)."""
from __future__ import annotations

import json

import pytest

from mitlkit.automata.compile import compile_tba
from mitlkit.exporters import FORMATS, export_text
from mitlkit.exporters.json import load_tba
from mitlkit.logic.parser import parse
from mitlkit.systems.product import BuchiWTS
from mitlkit.systems.wts import WTS
from tests.support.paths import WTS_EXAMPLE

FORMULAS = ["F[2,5] green", "G (p -> F[1/2,2] q)", "p U[1,3] q", "G[0,2] p", "X[0,1) q && G(0,inf) !q",
            "F (p && F[0,1] q)", "G F p", "(p R[1/3,1] q) || X(0,2] r"]
EXAMPLE = WTS_EXAMPLE


@pytest.mark.parametrize("text", FORMULAS)
def test_compiled_automata_export_in_every_format(text, checks):
    tba = compile_tba(parse(text))
    doc = checks.check_uppaal(export_text(tba, "uppaal"))
    tck = checks.parse_tchecker(export_text(tba, "tchecker"))
    name = next(p for p in tck.processes if p not in ("Env", "Div"))
    assert len(tck.processes[name].edges) == len(tba.edges) + (len([e for q in tba.initial for e in tba.out_edges(q)]) if len(tba.initial) > 1 else 0)
    assert sum(t == name for t in doc.system) == 1
    dot = checks.check_dot(export_text(tba, "dot"))
    assert len([e for e in dot.edges if "__init" not in e[0]]) == len(tba.edges)
    assert load_tba(json.loads(export_text(tba, "json"))) == tba
    assert set(FORMATS) == {"json", "uppaal", "tchecker", "dot"}


@pytest.mark.parametrize("text", ["F[2,5] green", "G[0,3] !green", "green U[1,4] !green", "G F green"])
def test_compiled_product_exports(text, checks):
    wts = WTS.load(EXAMPLE)
    tba = compile_tba(parse(text))
    graph = BuchiWTS(wts, tba).explore()
    doc = checks.check_uppaal(export_text(graph, "uppaal"))
    (proc,) = doc.templates.values()
    assert len([loc for loc in proc.locations.values() if not loc.startswith("empty_")]) == 1 + len(graph.states) + len(graph.edges)
    tck = checks.parse_tchecker(export_text(graph, "tchecker", non_zeno=True))
    (p,) = [v for k, v in tck.processes.items() if k != "Div"]
    accepting = [q for q, loc in p.locations.items() if any(lab.startswith("accepting") for lab in loc.labels)
                 and not q.startswith("empty_")]  # empty_*: carries the label of an empty set, unreachable
    expected = len(graph.states) if not graph.acceptance else len(set().union(*graph.acceptance))
    assert len(accepting) == expected
    net = checks.check_uppaal(export_text((wts, tba), "uppaal"))
    assert len(net.templates) == 2 and net.queries
