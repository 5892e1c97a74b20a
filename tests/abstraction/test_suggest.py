"""`mitlkit abstract`: the warning when no transition survives, and `--suggest` (parameters that
satisfy the paper's conditions and keep transitions, checked here against the formulas by hand)."""
from __future__ import annotations

import json
import math
from fractions import Fraction
import re

import numpy as np

from mitlkit.abstraction import Abstraction
from mitlkit.abstraction.dynamics import GraphConstants, relative_norm
from mitlkit.cli import main
from mitlkit.datafiles import tomllib
from mitlkit.scenario import load_scenario
from tests.support.paths import EXAMPLES

SLOW = (EXAMPLES / "tiny.toml").read_text().replace("v_max = 8.0", "v_max = 2.0")


def test_no_surviving_transition_is_warned_with_the_v_max_the_start_needs(tmp_path, capsys):
    p = tmp_path / "slow.toml"
    p.write_text(SLOW)
    assert main(["abstract", str(p)]) == 0
    out, err = capsys.readouterr()
    assert re.search(r"^\s+1\s+0\s", out, re.M)                     # layer 1 is empty
    assert err.count("\n") == 1 and "warning: no transition survives" in err
    assert "needs v_max >= 3.072" in err and "--suggest" in err
    assert main(["abstract", str(EXAMPLES / "tiny.toml")]) == 0
    assert capsys.readouterr().err == ""


def test_suggest_prints_parameters_that_satisfy_the_conditions_and_keep_transitions(tmp_path, capsys):
    p = tmp_path / "slow.toml"
    p.write_text(SLOW)
    assert main(["abstract", str(p), "--suggest"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].startswith("suggested parameters (verified")
    new = tomllib.loads("\n".join(lines[1:]))
    assert set(new) == {"v_max", "lambda", "d_max", "dt", "horizon"}
    text = SLOW
    for key, value in new.items():
        text = re.sub(rf"^{key} = .*$", f"{key} = {value}", text, flags=re.M)
    q = tmp_path / "suggested.toml"
    q.write_text(text)
    sc = load_scenario(q)
    assert sc.d_max <= 0.5 and sc.lam == 0.2 and sc.horizon * sc.dt >= Fraction(4, 10)   # the same duration at least
    # the paper's (dmax) and (deltat), by hand, with M = sqrt(max N_i) R̄ and R̄ = max(K2 v, ||x̃(0)||)
    g = GraphConstants(sc.N, sc.edges)
    x0 = np.array([a.position for a in sc.agents])
    M = math.sqrt(max(g.degrees)) * max(g.K2 * sc.v_max, relative_norm(sc.edges, x0))
    v, lam, d, dt = sc.v_max, sc.lam, sc.d_max, float(sc.dt)
    assert d <= (1 - lam) ** 2 * v ** 2 / (4 * M * g.L)
    assert d / dt + M * g.L * dt <= (1 - lam) * v
    ab = Abstraction(sc)
    assert ab.conditions.paper_conditions_hold
    assert ab.joint_vmax_needed(ab.initial_configuration()) <= v
    assert ab.reachable_by_step(1).steps[0].states > 0             # transitions survive the joint check


def test_suggest_says_when_the_scenarios_own_parameters_already_keep_transitions(tmp_path, capsys):
    """tiny.toml plans as it is (well_posedness = 'joint'); the suggestion there is a stricter choice, not a
    repair, and must say so instead of silently proposing a grid thousands of times finer."""
    assert main(["abstract", str(EXAMPLES / "tiny.toml"), "--suggest"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].startswith("# the scenario's own parameters already keep transitions (96 joint states")
    assert "169 cells" in lines[0] and lines[1].startswith("suggested parameters")
    assert main(["abstract", str(EXAMPLES / "tiny.toml"), "--suggest", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["current"] == {"cells": 169, "first_layer_states": 96,
                                                            "well_posedness": "joint"}
    p = tmp_path / "slow.toml"
    p.write_text(SLOW)
    assert main(["abstract", str(p), "--suggest"]) == 0
    assert capsys.readouterr().out.startswith("suggested parameters")
