"""The plot's region labels (one per distinct box) and the input panel's title (formula failures
named as such, not as input failures)."""
from __future__ import annotations

import copy
from dataclasses import replace

from mitlkit.control.plot import input_panel_title, region_groups
from mitlkit.control.report import Check
from mitlkit.control.simulate import simulate_plan
from mitlkit.scenario import load_scenario, scenario_from_dict
from mitlkit.synthesis.planner import plan
from tests.support.paths import EXAMPLES
from mitlkit.datafiles import tomllib


def test_services_sharing_a_box_are_one_patch_with_one_label():
    d = tomllib.loads((EXAMPLES / "tiny.toml").read_text())
    d["services"]["q"] = copy.deepcopy(d["services"]["p"])        # q on p's box: drawn once, "p, q"
    groups = region_groups(scenario_from_dict(d))
    assert [names for _, names in groups] == [("p", "q"), ("r",)]


def test_input_panel_title_tells_a_formula_failure_from_an_input_failure():
    sc = load_scenario(EXAMPLES / "tiny.toml")
    report = simulate_plan(sc, plan(sc))
    assert input_panel_title(report) == "inputs vs v_max: input checks passed; all checks passed"
    formula = replace(report, checks=report.checks + (Check(0, "a1", 0, "formula", False, None, "x"),))
    assert input_panel_title(formula) == "inputs vs v_max: input checks passed; also FAILED: 1 formula check(s)"
    both = replace(formula, checks=formula.checks + (Check(0, "a2", 1, "input", False, -0.5, "y"),))
    assert input_panel_title(both) == ("inputs vs v_max: 1 input check(s) FAILED; also FAILED: "
                                       "1 formula check(s)")
