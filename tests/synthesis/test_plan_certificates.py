"""Plan certificates (`plan --to tchecker|uppaal`): the real certificate of a plan verifies, and a
tampered one (a letter, a cell's services, the times) gets the reference semantics' answer on the
changed words, false for the changes that break a formula."""
from __future__ import annotations

from fractions import Fraction

import pytest

from mitlkit.logic.parser import parse
from mitlkit.logic.semantics import evaluate
from mitlkit.logic.words import LassoWord
from mitlkit.scenario import load_scenario
from mitlkit.synthesis.planner import plan
from mitlkit.synthesis.plan_json import read_plan
from mitlkit.synthesis.result import Plan
from tests.support.certificates import check_plan_certificate, flip_letter, interpreter_cycle, scale_gaps, tchecker_cycle
from tests.support.paths import EXAMPLES


@pytest.fixture(scope="module")
def tiny_plan() -> Plan:
    p = plan(load_scenario(EXAMPLES / "tiny.toml"))
    assert p.found
    return p


def retimed(w: LassoWord, j: int | None = None, flip: str | None = None, factor: int = 1) -> LassoWord:
    """`w` with `flip` toggled at listed position j (and its repetitions) and times scaled."""
    def entry(n, e):
        return e[0] * factor, e[1] ^ {flip} if n == j and flip else e[1]
    n0 = len(w.prefix)
    return LassoWord(tuple(entry(n, e) for n, e in enumerate(w.prefix)),
                     tuple(entry(n0 + n, e) for n, e in enumerate(w.loop)), w.shift * factor)


def test_tiny_plan_certificate_verifies_and_tampering_is_caught(checks, tiny_plan):
    text = check_plan_certificate(checks, tiny_plan)
    failing = 0
    for a in tiny_plan.agents:
        f = parse(a.formula)
        prop = sorted(parse(a.formula).atoms())[0]
        for j in range(len(a.cells)):
            expected = evaluate(f, retimed(a.word, j, prop))
            tampered = flip_letter(text, j, f"{a.name}_{prop}")
            assert interpreter_cycle(checks, tampered) == expected
            assert tchecker_cycle(tampered) in (expected, None)
            failing += not expected
    assert failing >= 1
    assert not all(evaluate(parse(a.formula), retimed(a.word, factor=2)) for a in tiny_plan.agents)
    stretched = scale_gaps(text, 2)  # every step twice as long: some deadline is missed
    assert not interpreter_cycle(checks, stretched) and tchecker_cycle(stretched) in (False, None)


def test_loaded_plan_gives_the_same_certificate(tiny_plan):
    from mitlkit.exporters import export_certificate as export
    from mitlkit.synthesis.export import plan_certificate

    loaded = read_plan(tiny_plan.to_json())
    assert export(plan_certificate(loaded), "tchecker") == export(plan_certificate(tiny_plan), "tchecker")


def test_plan_command_writes_the_certificates(tmp_path, checks):
    from mitlkit.cli import main

    out = tmp_path / "out"
    assert main(["plan", str(EXAMPLES / "tiny.toml"), "-o", str(out), "--to", "tchecker", "--to", "uppaal",
                 "--no-progress"]) == 0
    text = (out / "certificate.tck").read_text()
    assert interpreter_cycle(checks, text) and tchecker_cycle(text) in (True, None)
    checks.check_uppaal((out / "certificate.xml").read_text())
    assert (out / "plan.json").is_file()


def test_team_formula_is_read_by_the_certificate_and_a_tampered_team_word_fails(checks):
    """With a team formula the certificate has one more reader, φ_team's network on the team's
    word: the real one verifies (TChecker too), and flipping `a.left` at a position of the plan's
    loop, which breaks the recurring meeting, makes it fail; the reference semantics agrees."""
    from mitlkit.synthesis.export import plan_certificate
    from tests.synthesis.test_team import corridor

    sc = corridor(1.0, 0.3, team="G F[0,1] (a.left && b.left)")
    p = plan(sc)
    assert p.found and p.team is not None
    cert = plan_certificate(p)
    assert [r.name for r in cert.readers] == ["a", "b", "team"]
    text = check_plan_certificate(checks, p)
    assert tchecker_cycle(text) in (True, None)
    f = parse(p.team.formula)
    k0 = p.loop.start
    met = [j for j in range(k0, len(p.agents[0].cells)) if "a.left" in p.team.word.letter(j)]
    assert met
    for j in met:
        assert not evaluate(f, retimed(p.team.word, j, "a.left"))
        tampered = flip_letter(text, j, "team_a_left")
        assert not interpreter_cycle(checks, tampered)
        assert tchecker_cycle(tampered) in (False, None)


@pytest.mark.slow
def test_product_export_composes_the_team_automaton(checks):
    """`plan --to` exports T_p ⊗ A_1 ⊗ … ⊗ A_N ⊗ A_team: the TChecker file's check reads A_team's
    acceptance and answers yes for the (narrow) corridor's meeting, no once A_team is replaced by
    `G a.left` (a must reach the right end); JSON and DOT carry the team automaton and where its
    propositions hold."""
    import dataclasses
    import json

    from mitlkit.exporters import export_text
    from mitlkit.synthesis.automata import flat_automaton
    from mitlkit.synthesis.export import product_network
    from tests.support.certificates import HEADER, tchecker_cycle
    from tests.synthesis.test_team import corridor

    p = plan(corridor(0.5, 0.0, team="G F[0,1] (a.left && b.left)"))   # a narrow corridor: a small product
    net = product_network(p)
    assert net.team is not None and {h[0] for h in net.team.holds} == {"a.left", "b.left"}
    text = export_text(net, "tchecker")
    assert "accepting_team" in HEADER.search(text).group(2)
    checks.parse_tchecker(text)
    doc = json.loads(export_text(net, "json"))
    assert doc["team"]["holds"][0]["proposition"] == "a.left" and doc["team"]["holds"][0]["states"]
    assert "cluster_team_tba" in export_text(net, "dot")
    never = dataclasses.replace(net, team=dataclasses.replace(net.team, tba=flat_automaton(parse("G a.left"), "A_team"),
                                                              holds=net.team.holds[:1]))
    assert tchecker_cycle(text) in (True, None)
    assert tchecker_cycle(export_text(never, "tchecker")) in (False, None)
