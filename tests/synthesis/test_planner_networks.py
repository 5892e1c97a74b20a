"""The planner with each agent's network of components (default) against the flat TBAs (`flat=True`).

Differential on the small scenarios of test_planner.py: both find a plan or both prove there is
none, in lasso and in horizon mode, with the pruned and the product Step 4; every plan is
re-checked independently (geometry, the agents' words, acceptance, the reference semantics). A
response conjunction whose flat TBA is beyond a small compile budget still plans through its network.
"""
from __future__ import annotations

import pytest

from mitlkit.abstraction.abstraction import Abstraction
from mitlkit.automata.compile import compile_tba
from mitlkit.automata.network import Network
from mitlkit.errors import CompileBudgetExceeded
from mitlkit.logic.parser import parse
from mitlkit.scenario import scenario_from_dict
from mitlkit.synthesis.planner import plan
from tests.synthesis.test_planner import SMALL_REGIONS, check_lasso_plan, check_plan, pull_scenario, small_dict


@pytest.mark.parametrize("formulas", [
    ["G F[0,0.5] {p} && G F[0,0.5] {q}", "G !{far}"],
    ["G ({p} -> F[0,0.3] {q})", "F[0.2,0.6] ({q} && F[0.1,0.4] {p})"],
    ["G F[0,0.2] {p} && G !{p}", "G !{far}"],
    ["G (F[0,0.3] {p} && F[0,0.3] {q})", "G !{p}", "G F[0,0.4] {q}"],
])
def test_lasso_plans_with_networks_and_flat_automata_agree(formulas):
    sc = scenario_from_dict(small_dict(formulas, SMALL_REGIONS), source="small.toml")
    ab = Abstraction(sc)
    plans = [plan(sc, abstraction=ab, mode="lasso", flat=flat) for flat in (False, True)]
    assert plans[0].found == plans[1].found, (formulas, plans[0].reason, plans[1].reason)
    assert all(isinstance(a, Network) for a in plans[0].source[1])
    assert not any(isinstance(a, Network) for a in plans[1].source[1])
    assert plans[0].steps[0].title == "network of components per agent" and plans[1].steps[0].title == "TBA per agent"
    for p in plans:
        if p.found:
            check_lasso_plan(sc, p)


@pytest.mark.parametrize("boxes", [((([2.62, 5.0], [2.76, 5.14]), ([7.24, 5.0], [7.38, 5.14]))),
                                   ((([2.62, 5.0], [2.76, 5.14]), ([6.82, 5.0], [6.96, 5.14])))])
def test_horizon_plans_with_networks_and_flat_automata_agree(boxes):
    sc = scenario_from_dict(pull_scenario(*boxes), source="pull")
    ab = Abstraction(sc)
    for engine in ("pruned", "product"):
        found = []
        for flat in (False, True):
            p = plan(sc, abstraction=ab, mode="horizon", decentralized=False, centralized=engine, flat=flat)
            found.append(p.found)
            if p.found:
                check_plan(sc, p)
        assert found[0] == found[1], engine


def test_a_response_conjunction_beyond_the_flat_budget_plans_through_its_network():
    formula = ("G ({p} -> F[0,0.3] {q}) && G ({q} -> F[0,0.2] {p}) && G ({p} -> F[0.1,0.3] !{q}) "
               "&& G F[0,0.4] {p}")
    sc = scenario_from_dict(small_dict([formula, "G !{far}"], SMALL_REGIONS), source="small.toml")
    with pytest.raises(CompileBudgetExceeded):  # its flat TBA has 77 locations and 1,989 edges
        compile_tba(parse(sc.agents[0].formula_text), max_locations=40)
    p = plan(sc, mode="lasso")
    check_lasso_plan(sc, p)
    assert p.source[1][0].stats()["components"] == 8 and p.source[1][0].stats()["locations"] < 40
