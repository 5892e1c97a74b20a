"""Every export format on every kind of object, checked by the independent checkers of conftest.py."""
from __future__ import annotations

import types
from fractions import Fraction

import pytest

from mitlkit.automata.tba import ClockConstraint as C, Edge, TimedBuchiAutomaton
from mitlkit.errors import InputError
from mitlkit.exporters import FORMATS, export_text, write
from mitlkit.exporters.model import Agent, AgentNetwork
from mitlkit.systems.wts import WTS, Transition
from tests.support.paths import WTS_EXAMPLE

EXAMPLE = WTS_EXAMPLE


def generalized_tba() -> TimedBuchiAutomaton:
    """Two acceptance sets, two initial locations, an invariant, a negative literal, rational bounds."""
    return TimedBuchiAutomaton(
        ("a", "b", "c"), {"a", "b"}, ("x", "y"),
        (Edge("a", "b", {"p"}, {"q"}, (C("x", "<", Fraction(1, 3)),), {"y"}),
         Edge("b", "c", {"q"}, (), (C("y", ">=", Fraction(1, 2)), C("x", "<=", 4)), {"x"}),
         Edge("c", "a", (), {"p"}, (C("x", ">", 0),), {"x", "y"}),
         Edge("c", "c", {"p", "q"}, (), (), {"x"})),
        {"p", "q"}, ({"a"}, {"c"}), {"b": (C("y", "<=", Fraction(5, 2)),), "c": (C("x", "<", 3),)}, name="gen")


def safety_tba() -> TimedBuchiAutomaton:
    """G[0,1] p as a one-location safety automaton (no acceptance set)."""
    return TimedBuchiAutomaton(("s", "done"), {"s"}, ("c",),
                               (Edge("s", "s", {"p"}, (), (C("c", "<=", 1),)), Edge("s", "done", (), (), (C("c", ">", 1),)),
                                Edge("done", "done")), {"p"}, (), name="safe")


def two_agents() -> AgentNetwork:
    """Two coupled agents on a 2-cell line with δt = 1/2: r1 may enter b only while r2 is in a."""
    def wts(name: str) -> WTS:
        return WTS(("a", "b"), {"a"}, {f"{name}_at_b"}, (("b", {f"{name}_at_b"}),),
                   (Transition("a", "a", Fraction(1, 2), '["a", "a"]'), Transition("a", "b", Fraction(1, 2), '["a", "a"]'),
                    Transition("b", "b", Fraction(1, 2), '["b", "a"]'), Transition("b", "b", Fraction(1, 2), '["b", "b"]'),
                    Transition("b", "a", Fraction(1, 2), '["b", "b"]')), name)

    reach = TimedBuchiAutomaton(("w", "ok"), {"w"}, ("c",),
                                (Edge("w", "w", (), (), (C("c", "<=", 3),)), Edge("w", "ok", {"r1_at_b"}, (), (C("c", "<=", 3),)),
                                 Edge("ok", "ok")), {"r1_at_b"}, ({"ok"},), name="F_0_3_r1_at_b")
    return AgentNetwork((Agent("r1", wts("r1"), reach, ("r2",)), Agent("r2", wts("r2"), None, ("r1",))), name="line")


def buchi_graph():
    """A hand-made explicit Büchi WTS with tuple states, as the product's explore() returns them."""
    s = [("s0", "q0", (0,)), ("s1", "q0", (1,)), ("s0", "q1", (0,))]
    return types.SimpleNamespace(
        name="TxA", states=s, initial={s[0]},
        edges=[(s[0], s[1], Fraction(1)), (s[1], s[2], Fraction(3, 2)), (s[2], s[2], Fraction(2))],
        labels={s[0]: {"green"}, s[2]: {"green"}}, acceptance=[{s[2]}])


def objects(paper):
    wts = WTS.load(EXAMPLE)
    return {
        "paper_2_5": paper(2, 5),
        "paper_rational": paper(Fraction(3, 2), Fraction(7, 3)),
        "generalized": generalized_tba(),
        "safety": safety_tba(),
        "wts": wts,
        "wts_x_tba": (wts, paper(2, 5)),
        "buchi": buchi_graph(),
        "network": two_agents(),
    }


NAMES = ["paper_2_5", "paper_rational", "generalized", "safety", "wts", "wts_x_tba", "buchi", "network"]


@pytest.mark.parametrize("name", NAMES)
def test_every_format_is_well_formed(name, paper, checks):
    obj = objects(paper)[name]
    checks.check_uppaal(export_text(obj, "uppaal"))
    with pytest.raises(InputError, match="TChecker exports only"):
        export_text(obj, "uppaal", non_zeno=True)
    for non_zeno in (False, True):
        tck = checks.parse_tchecker(export_text(obj, "tchecker", non_zeno=non_zeno))
        # the header's Büchi list: every label is carried by some location, position always
        carried = {lab for p in tck.processes.values() for loc in p.locations.values() for lab in loc.labels}
        (command,) = [c for c in tck.comments if c.startswith("Büchi check: tck-liveness")]
        listed = command.split(" -l ")[1].split()[0].split(",")
        assert "position" in listed and set(listed) <= carried, (listed, carried)
        assert ("nonzeno" in listed) == (non_zeno or name in ("paper_2_5", "paper_rational", "generalized", "safety"))
    checks.check_dot(export_text(obj, "dot"))
    import json

    assert json.loads(export_text(obj, "json"))["kind"] in ("tba", "wts", "buchi_wts", "network")


def test_tba_uppaal_reads_one_letter_per_position(paper, checks):
    doc = checks.check_uppaal(export_text(paper(Fraction(3, 2), Fraction(7, 3)), "uppaal"))
    assert doc.system == ["Env", "F_c1_c2_green"]
    env, tba = doc.templates["Env"], doc.templates["F_c1_c2_green"]
    assert doc.globals["green"] == "bool" and doc.globals["read"] == "chan"
    assert "const int SCALE = 6;" in doc.root.find("declaration").text
    # the letter is set in committed locations only, then read; the next letter needs t > 0
    setters = [t for t in env.transitions if t.assignment and "green" in t.assignment]
    assert {t.assignment for t in setters} == {"green = true", "green = false"}
    assert all(t.source in env.committed for t in setters)
    reads = [t for t in env.transitions if t.synchronisation == "read!"]
    assert len(reads) == 1 and reads[0].source in env.committed and reads[0].assignment == "Env_t = 0"
    back = [t for t in env.transitions if t.target == env.init and t.source not in env.committed]
    assert [t.guard for t in back] == ["Env_t > 0"]
    assert env.init in env.committed  # the first position is at time 0
    # one UPPAAL transition per TBA edge, each reading; c1 = 3/2, c2 = 7/3 scaled by 6
    assert len(tba.transitions) == 6 and all(t.synchronisation == "read?" for t in tba.transitions)
    guards = {t.guard for t in tba.transitions}
    assert "green && F_c1_c2_green_c <= 14 && F_c1_c2_green_c >= 9" in guards
    assert doc.queries[0][0] == "E<> (F_c1_c2_green.q1) && Env.wait && Env_t > 0" and "Exact" in doc.queries[0][1]


def test_queries_say_what_they_mean(paper, checks):
    wts = WTS.load(EXAMPLE)
    # a safety automaton read by a WTS: an infinite path is a non-Zeno run, E[] not deadlock is exact
    (q,) = checks.check_uppaal(export_text((wts, safety_tba()), "uppaal")).queries
    assert q[0] == "E[] not deadlock" and "Exact" in q[1]
    # the same automaton read by the free letter process: Zeno runs exist, only a necessary condition
    q, sufficient = checks.check_uppaal(export_text(safety_tba(), "uppaal")).queries
    assert q[0] == "E[] not deadlock" and "Necessary condition only" in q[1] and "Zeno" in q[1]
    assert sufficient[0] == "E<> (safe.done) && Env.wait && Env_t > 0" and "Sufficient condition only" in sufficient[1]
    # absorbing acceptance read by a WTS: exact reachability
    (q,) = checks.check_uppaal(export_text((wts, paper(2, 5)), "uppaal")).queries
    assert q[0] == "E<> (F_c1_c2_green.q1)" and "Exact" in q[1]
    # a network: joint moves may dead-end, so reachability is only necessary, and is asked between ticks
    (q,) = checks.check_uppaal(export_text(two_agents(), "uppaal")).queries
    assert q[0] == "E<> (r1_A.ok) && Scheduler.idle" and "Necessary condition" in q[1]
    # every comment says what a yes and what a no mean
    for obj in (safety_tba(), paper(2, 5), generalized_tba(), (wts, paper(2, 5)), two_agents(), wts, buchi_graph()):
        for formula, comment in checks.check_uppaal(export_text(obj, "uppaal")).queries:
            assert "Yes" in comment and "No" in comment, (formula, comment)


def test_non_absorbing_acceptance_gets_an_honest_necessary_query(checks):
    doc = checks.check_uppaal(export_text(generalized_tba(), "uppaal"))
    assert len(doc.queries) == 2
    assert all("Necessary condition only" in c and "tck-liveness" in c for _, c in doc.queries)
    tba = doc.templates["gen"]
    assert tba.init == "start" and len([t for t in tba.transitions if t.source == "start"]) == 2  # edges of a and b


def test_wts_uppaal_positions_are_the_weights(checks):
    wts = WTS.load(EXAMPLE)
    doc = checks.check_uppaal(export_text(wts, "uppaal"))
    t = doc.templates["paper_fig1"]
    assert "const int SCALE = 2;" in doc.root.find("declaration").text
    guards = sorted(x.guard for x in t.transitions if x.guard)
    assert guards == ["paper_fig1_t == 1", "paper_fig1_t == 2", "paper_fig1_t == 3", "paper_fig1_t == 4"]  # weights ×2
    first = [x for x in t.transitions if x.source == "start"]
    assert [x.assignment for x in first] == ["green = true"] and first[0].target == "s0"
    assert {"start", "s0", "s1", "s2"} <= t.committed


def test_buchi_graph_query_is_exact(checks):
    doc = checks.check_uppaal(export_text(buchi_graph(), "uppaal"))
    formula, comment = doc.queries[0]
    assert formula == "E<> (TxA.s0_q1_0)" and "Exact" in comment
    g = buchi_graph()
    g.edges = g.edges[:2]  # no cycle through the accepting state any more
    doc = checks.check_uppaal(export_text(g, "uppaal"))
    assert doc.queries[0][0] == "E<> (false)"


def test_tchecker_labels_and_non_zeno_gadget(paper, checks):
    plain = checks.parse_tchecker(export_text(paper(2, 5), "tchecker"))
    tba = plain.processes["F_c1_c2_green"]
    assert tba.locations["q1"].labels == ["accepting"] and not tba.locations["q0"].labels
    assert plain.syncs == [[["Env", "read"], ["F_c1_c2_green", "read"]]]
    # the position marker: Env's last committed location, left only by the read
    env = plain.processes["Env"]
    (marked,) = [q for q, loc in env.locations.items() if loc.labels]
    assert env.locations[marked].labels == ["position"] and env.locations[marked].committed
    assert [e.event for e in env.edges if e.source == marked] == ["read"]
    # a TBA's TChecker export always demands time divergence
    div = plain.processes["Div"]
    assert div.locations["d1"].labels == ["nonzeno"] and div.locations["d1"].committed
    (enter,) = [e for e in div.edges if e.target == "d1"]
    assert enter.guard == [("Div_z", ">=", 1)] and enter.do == ["Div_z=0"]
    assert any("tck-liveness -a couvscc -l accepting,position,nonzeno FILE" in c for c in plain.comments)
    assert export_text(paper(2, 5), "tchecker", non_zeno=True) == export_text(paper(2, 5), "tchecker")
    # a WTS-driven export needs no gadget: it gets one only on request
    assert "Div" not in checks.parse_tchecker(export_text((WTS.load(EXAMPLE), paper(2, 5)), "tchecker")).processes
    assert "Div" in checks.parse_tchecker(export_text((WTS.load(EXAMPLE), paper(2, 5)), "tchecker", non_zeno=True)).processes
    gen = checks.parse_tchecker(export_text(generalized_tba(), "tchecker"))
    labels = {q: loc.labels for q, loc in gen.processes["gen"].locations.items()}
    assert labels == {"start": [], "a": ["accepting_0"], "b": [], "c": ["accepting_1"]}
    safe = checks.parse_tchecker(export_text(safety_tba(), "tchecker"))
    assert all(loc.labels == ["accepting"] for loc in safe.processes["safe"].locations.values())


def test_tchecker_network_synchronises_every_agent(checks):
    doc = checks.parse_tchecker(export_text(two_agents(), "tchecker"))
    syncs = sorted((s[0][1], tuple(p for p, _ in s)) for s in doc.syncs)
    assert syncs == [("go", ("Scheduler", "r1", "r2")), ("move_r1", ("Scheduler", "r1")),
                     ("move_r2", ("Scheduler", "r2")), ("read_r1", ("r1", "r1_A"))]
    r1 = doc.processes["r1"]
    coupled = [e for e in r1.edges if e.event == "move_r1" and e.source == "a" and e.target == "m_b"]
    assert [e.guard for e in coupled] == [[("cell_r2", "==", 0)]]  # r2 must be in a
    assert doc.processes["Scheduler"].locations["idle"].invariant == [("Scheduler_t", "<=", 1)]


def test_network_needs_one_delta_t():
    net = two_agents()
    bad = AgentNetwork((net.agents[0], Agent("r2", WTS(("a", "b"), {"a"}, set(), (), (
        Transition("a", "b", Fraction(1)), Transition("b", "a", Fraction(1)))), None, ("r1",))))
    with pytest.raises(InputError, match="same δt"):
        export_text(bad, "uppaal")


def test_dot_shapes(paper, checks):
    dot = checks.check_dot(export_text(paper(2, 5), "dot"))
    assert sum("doublecircle" in a for a in dot.nodes.values()) == 1
    assert sum("shape=point" in a for a in dot.nodes.values()) == 1
    assert len([e for e in dot.edges if not e[0].startswith('"__init')]) == 6
    assert any('label="green; c <= 5 && c >= 2 / c := 0"' in f"label={e[2].split('label=', 1)[1]}" for e in dot.edges if "label=" in e[2])
    wdot = checks.check_dot(export_text(WTS.load(EXAMPLE), "dot"))
    assert {e[2] for e in wdot.edges if e[2]} == {'label="1"', 'label="3/2"', 'label="2"', 'label="1/2"'}


def test_api_and_atomic_write(paper, tmp_path):
    assert FORMATS == ("json", "uppaal", "tchecker", "dot")
    with pytest.raises(InputError, match="unknown export format"):
        export_text(paper(2, 5), "smv")
    with pytest.raises(InputError, match="cannot export"):
        export_text(object(), "dot")
    target = tmp_path / "out.xml"
    with pytest.raises(InputError):
        write(object(), "uppaal", target)
    assert not target.exists() and list(tmp_path.iterdir()) == []
    write(paper(2, 5), "uppaal", target)
    assert target.read_text(encoding="utf-8") == export_text(paper(2, 5), "uppaal")
    with pytest.raises(InputError, match="does not exist"):
        write(paper(2, 5), "dot", tmp_path / "missing" / "a.dot")


def test_json_module_does_not_shadow_the_standard_library():
    import json
    import mitlkit.exporters.json as ours

    assert json.__name__ == "json" and hasattr(json, "JSONDecodeError")
    assert ours.json is json and ours.__name__ == "mitlkit.exporters.json"


def test_awkward_names_become_distinct_identifiers(checks):
    """Keywords, spaces, digits first and names that sanitize alike never collide or break a tool."""
    locs = ("int", "a b", "a_b", "1st", "q|x=1/2", "ü")
    edges = tuple(Edge(locs[k], locs[(k + 1) % len(locs)], {"clock"} if k % 2 else set(), set(),
                       (C("x y", "<=", Fraction(k + 1, 2)),), {"x y"}) for k in range(len(locs)))
    tba = TimedBuchiAutomaton(locs, {"int"}, ("x y",), edges, {"clock", "chan"}, ({"a b", "1st"},), name="system")
    doc = checks.check_uppaal(export_text(tba, "uppaal"))
    (tpl,) = [t for n, t in doc.templates.items() if n != "Env"]
    names = list(tpl.locations.values())
    assert len(set(names)) == len(locs) and all(__import__("re").fullmatch(r"[A-Za-z_]\w*", n) for n in names)
    assert "clock" not in doc.globals and "chan" not in doc.globals  # keywords renamed
    tck = checks.parse_tchecker(export_text(tba, "tchecker"))
    (p,) = [v for n, v in tck.processes.items() if n not in ("Env", "Div")]
    assert len(p.locations) == len(locs) and len(p.edges) == len(edges)
    assert sum("accepting" in loc.labels for loc in p.locations.values()) == 2
    dot = checks.check_dot(export_text(tba, "dot"))
    assert len(dot.nodes) == len(locs) + 1


@pytest.mark.skipif(__import__("shutil").which("dot") is None, reason="Graphviz `dot` is not installed (optional check)")
@pytest.mark.parametrize("name", NAMES)
def test_graphviz_accepts_the_dot(name, paper, tmp_path):
    import subprocess

    path = tmp_path / "g.dot"
    path.write_text(export_text(objects(paper)[name], "dot"), encoding="utf-8")
    done = subprocess.run(["dot", "-Tsvg", str(path), "-o", str(tmp_path / "g.svg")], capture_output=True, text=True, timeout=60)
    assert done.returncode == 0 and not done.stderr.strip(), done.stderr


class _Ring:
    """An implicit TransitionSystem (tuple states, tuple actions), as the abstraction provides them."""

    def initial_states(self):
        return ((0, "x"),)

    def label(self, s):
        return frozenset({"p"}) if s[0] == 1 else frozenset()

    def successors(self, s):
        n = ((s[0] + 1) % 3, "x")
        return ((("go", s[0]), n, Fraction(1, 3)),)


def test_implicit_transition_systems_and_products_are_explored(paper, checks):
    import json

    from mitlkit.exporters.model import explicit_wts
    from mitlkit.systems.product import BuchiWTS

    w = explicit_wts(_Ring(), "T")
    assert w.states == ("(0, 'x')", "(1, 'x')", "(2, 'x')") and w.initial == {"(0, 'x')"}
    assert [t.action for t in w.transitions] == ['["go", "0"]', '["go", "1"]', '["go", "2"]']
    assert w.label("(1, 'x')") == {"p"} and w.weights() == (Fraction(1, 3),) * 3
    for fmt in FORMATS:
        assert export_text(_Ring(), fmt) == export_text(w, fmt)
    product = BuchiWTS(WTS.load(EXAMPLE), paper(2, 5))
    assert export_text(product, "uppaal") == export_text(product.explore(), "uppaal")
    doc = json.loads(export_text(product, "json"))
    assert doc["kind"] == "buchi_wts" and len(doc["states"]) == len(product.explore().states)
    checks.parse_tchecker(export_text(product, "tchecker", non_zeno=True))


def test_box_cover_is_exact_on_random_point_sets():
    """Every box lies inside the set, the boxes cover it, and the first starts at its smallest point
    (random sets of up to 60 points in 1 to 3 coordinates)."""
    import itertools
    import random

    from mitlkit.exporters.networks import box_cover

    rng = random.Random(23)
    for _ in range(200):
        dim = rng.randint(1, 3)
        points = {tuple(rng.randrange(6) for _ in range(dim)) for _ in range(rng.randint(1, 60))}
        boxes = box_cover(points)
        union = set()
        for box in boxes:
            inside = set(itertools.product(*(range(lo, hi + 1) for lo, hi in box)))
            assert inside <= points
            union |= inside
        assert union == points and tuple(lo for lo, _ in boxes[0]) == min(points)
