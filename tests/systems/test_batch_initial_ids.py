"""The batch engine's state ids of the initial states when its id map is a dict (more than 16,384
automaton states): ids follow the map's order, so the codes of the initial states are those ids'
codes (found by tests/cli/test_cli_fuzz.py: `p R(1,13374] p --least-time` was an InternalCheckError)."""
from __future__ import annotations

import pytest

from mitlkit.logic.parser import parse
from mitlkit.systems.emptiness import search, to_automaton
from mitlkit.systems.product import BuchiWTS
from mitlkit.systems.wts import WTS, Transition


@pytest.mark.parametrize("bound", [8000, 8191])  # 16,004 and 16,386 network states: dense and dict id maps
def test_batch_and_dfs_agree_past_the_dense_id_map(bound):
    wts = WTS(("s0",), frozenset({"s0"}), frozenset({"p"}), (("s0", frozenset({"p"})),),
              (Transition("s0", "s0", 1),))
    f = parse(f"p R(1,{bound}] p")
    automaton, _ = to_automaton(f, network=True)
    runs = {}
    for engine in ("dfs", "batch"):
        found = search(BuchiWTS(wts, automaton), strategy="least_time", engine=engine, formulas=[f])
        assert found.run is not None  # re-checked against the semantics by `search`
        runs[engine] = (found.run.duration, found.run.period)
    assert runs["dfs"] == runs["batch"]
