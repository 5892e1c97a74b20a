"""The Büchi conditions of the exports, checked by conftest's interpreters over every run (no
external tool): reads, delays and the gadget's steps alike.

Regression for issue 13: the old TChecker export listed only `accepting` (and `nonzeno`), so a run
that stopped reading while time passed in an accepting location counted as accepted; the
interpreters, which explore every step, find that run in the old file and none in the new one.
The UPPAAL queries are evaluated the same way and must mean what their comments say.
"""
from __future__ import annotations

import re

import pytest

from mitlkit.automata.compile import compile_tba
from mitlkit.automata.tba import ClockConstraint as C, Edge, TimedBuchiAutomaton
from mitlkit.exporters import export_text
from mitlkit.exporters.liveness import NONZENO, POSITION
from mitlkit.logic.parser import parse
from mitlkit.systems.wts import WTS, Transition
from tests.support.paths import WTS_EXAMPLE


def header_labels(text: str) -> list[str]:
    return re.search(r"^# Büchi check: tck-liveness -a \w+ -l (\S+) FILE$", text, re.M).group(1).split(",")


def without_position(text: str) -> str:
    """The export as it was before issue 13: no position marker, not in the header's list either."""
    old = text.replace(" : labels: position}", "}").replace("{labels: position}", "{}").replace(",position", "")
    assert "position" not in "\n".join(line.split("#")[0] for line in old.splitlines())
    return old


def tchecker(text: str, checks, granularity: int = 2):
    return checks.Interpreter(checks.parse_tchecker(text), granularity)


@pytest.mark.parametrize("formula", ["F[1,2] p && G[0,3] !p", "(p U[1,2] q) && G[1,3] !q", "F[0,1] p && G !p"])
def test_interpreter_catches_the_old_export_with_finitely_many_reads(formula, checks):
    text = export_text(compile_tba(parse(formula)), "tchecker")
    assert header_labels(text) == ["accepting", POSITION, NONZENO]
    assert not tchecker(text, checks).buchi(header_labels(text))
    old = without_position(text)
    assert header_labels(old) == ["accepting", NONZENO]
    assert tchecker(old, checks).buchi(header_labels(old))  # Env waits forever, the TBA never reads again


@pytest.mark.parametrize("formula,sat", [("F[1,2] p", True), ("G F[0,1] p", True), ("F(0,1) p && G[1,inf) !p", True),
                                         ("G[1,inf) p && G[1,inf) !p", False), ("G !p && F[0,2] p", False)])
def test_interpreter_verdicts_on_the_tba_export(formula, sat, checks):
    text = export_text(compile_tba(parse(formula)), "tchecker")
    assert tchecker(text, checks).buchi(header_labels(text)) == sat


def test_interpreter_checks_time_divergence(checks):
    """G[1,inf) p && G[1,inf) !p has only Zeno 'models'; without nonzeno the interpreter finds one
    (zero-delay steps are excluded, so the run must stop reading: position catches that too)."""
    text = export_text(compile_tba(parse("G[1,inf) p && G[1,inf) !p")), "tchecker")
    it = tchecker(text, checks)
    assert not it.buchi(header_labels(text))
    assert it.buchi(["accepting", POSITION]) is False  # in discrete time there are no Zeno runs either
    assert it.buchi(["accepting", NONZENO]) is True  # but a run that stops reading before time 1 exists


def test_wts_driven_exports_need_no_gadget(checks, paper):
    wts = WTS.load(WTS_EXAMPLE)
    for tba, sat in ((paper(2, 5), True), (compile_tba(parse("G !green")), False)):
        text = export_text((wts, tba), "tchecker")
        assert NONZENO not in header_labels(text) and POSITION in header_labels(text)
        assert tchecker(text, checks, 1).buchi(header_labels(text)) == sat


# -- UPPAAL queries mean what their comments say ------------------------------------------------
def time_locked() -> TimedBuchiAutomaton:
    """q is absorbing but entered with c == 3 under the invariant c <= 3: the next position, strictly
    later, cannot come. No timed word is accepted, although q is reachable."""
    return TimedBuchiAutomaton(("a", "q"), {"a"}, ("c",),
                               (Edge("a", "a"), Edge("a", "q", constraints=(C("c", "==", 3),)), Edge("q", "q", resets={"c"})),
                               frozenset(), ({"q"},), {"q": (C("c", "<=", 3),)}, name="locked")


def test_uppaal_query_asks_for_a_delay_after_reaching_the_accepting_location(checks):
    doc = checks.check_uppaal(export_text(time_locked(), "uppaal"))
    ((formula, comment),) = doc.queries
    assert formula == "E<> (locked.q) && Env.wait && Env_t > 0" and "Exact" in comment
    it = checks.UppaalInterpreter(doc, 2)
    assert it.query("E<> (locked.q)")  # the old query: reachable, a wrong "exact" yes
    assert not it.query(formula)
    text = export_text(time_locked(), "tchecker")
    assert not tchecker(text, checks).buchi(header_labels(text))


def _wts() -> WTS:
    return WTS(("s0", "s1"), {"s0"}, {"p"}, (("s1", {"p"}),),
               (Transition("s0", "s1", 1), Transition("s1", "s0", 2), Transition("s1", "s1", 1)), "W")


CASES = [  # (object, satisfiable?) — hand-derived
    (compile_tba(parse("F[1,2] p")), True), (compile_tba(parse("G[0,3] !p")), True),
    (compile_tba(parse("F[1,2] p && G[0,3] !p")), False), (compile_tba(parse("G F[0,1] p")), True),
    (compile_tba(parse("G (p -> F[0,1] !p)")), True), (time_locked(), False),
    ((_wts(), compile_tba(parse("F[1,2] p"))), True), ((_wts(), compile_tba(parse("G !p"))), False),
    ((_wts(), compile_tba(parse("G[0,1) !p"))), True), ((_wts(), compile_tba(parse("G F !p"))), True),
    ((_wts(), compile_tba(parse("F[0,1) p"))), False),
]


@pytest.mark.parametrize("k", range(len(CASES)))
def test_uppaal_queries_mean_what_their_comments_say(k, checks):
    obj, sat = CASES[k]
    doc = checks.check_uppaal(export_text(obj, "uppaal"))
    it = checks.UppaalInterpreter(doc, 2)
    assert doc.queries
    for formula, comment in doc.queries:
        yes = it.query(formula)
        if re.search(r"(^|\. )Exact", comment):
            assert yes == sat, (formula, comment)
        elif "Necessary condition only" in comment:
            assert yes or not sat, (formula, comment)
        elif "Sufficient condition only" in comment:
            assert sat or not yes, (formula, comment)
        else:
            raise AssertionError(f"query comment states no kind: {comment}")


# -- the shared mechanism refuses markers that would not mean a position -------------------------
def test_mark_positions_refuses_locations_that_are_not_hand_overs():
    from mitlkit.exporters.liveness import check_command, declare_empty_sets, mark_positions
    from mitlkit.exporters.ta import EdgeTA, Location, Process, TANetwork

    def network():
        net = TANetwork("n", "time scale 1", 1, liveness_labels=("accepting",))
        env = Process("Env", "set", [Location("set", committed=True), Location("wait"), Location("other", committed=True)])
        env.edges += [EdgeTA("set", "wait", event="read"), EdgeTA("wait", "set"), EdgeTA("other", "wait")]
        net.processes.append(env)
        return net, env

    net, env = network()
    with pytest.raises(ValueError, match="committed"):
        mark_positions(net, env, ["wait"], None)  # time may pass there
    with pytest.raises(ValueError, match="hand-over"):
        mark_positions(net, env, ["set", "other"], "read")  # 'other' leaves without reading
    with pytest.raises(ValueError, match="no location"):
        mark_positions(net, env, ["nowhere"], "read")
    net, env = network()
    mark_positions(net, env, ["set"], "read")
    assert env.locations[0].labels == [POSITION] and check_command(net) == "tck-liveness -a couvscc -l accepting,position FILE"
    declare_empty_sets(net, env)  # nothing carries 'accepting': an unreachable location does
    (empty,) = [loc for loc in env.locations if "accepting" in loc.labels]
    assert not any(e.target == empty.name for e in env.edges)
