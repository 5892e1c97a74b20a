"""Every number a user writes is bounded (magnitude ≤ 10^12, ≤ 10^6 clock ticks per time unit):
formulas in every command, word times, WTS weights, scenario formulas; constants at the bounds
work in every engine, or stop at a budget with exit 2."""
from __future__ import annotations

import json

import pytest

from mitlkit.cli import main
from tests.support.paths import EXAMPLES

WTS = str(EXAMPLES / "wts_example.json")
WORD = str(EXAMPLES / "word_r1.json")
TINY = EXAMPLES / "tiny.toml"

#: (formula, column of the caret, words of the message)
PAST_THE_BOUNDS = [
    ("F[1e999,2e999] green", 3, "MAX_MAGNITUDE"),
    ("F[0,1e-300] green", 5, "about 10^300 clock ticks"),
    ("G (green -> F[0,1/999983] green) && F[0,1/999979] green", 41, "common denominator"),
]
#: every command a formula reaches, with small budgets (a case is quick whatever the constants)
COMMANDS = [
    ["parse"], ["parse", "--nnf", "--json"],
    ["eval", "--word", WORD], ["eval", "--word", WORD, "--engine", "automaton", "--max-states", "5000"],
    ["compile"], ["compile", "--to", "json"], ["compile", "--to", "uppaal"], ["compile", "--to", "tchecker"],
    ["compile", "--to", "dot"], ["compile", "--flat", "--to", "json"],
    ["check", "--wts", WTS, "--max-states", "5000"],
    ["check", "--wts", WTS, "--max-states", "5000", "--least-time"],
    ["check", "--wts", WTS, "--max-states", "5000", "--fewest-steps"],
    ["check", "--wts", WTS, "--max-states", "5000", "--subset-letters"],
    ["check", "--wts", WTS, "--max-states", "5000", "--flat"],
]


def run(capsys, *argv):
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


@pytest.mark.parametrize("formula, column, says", PAST_THE_BOUNDS)
def test_a_constant_past_the_bounds_is_refused_at_its_column_by_every_command(capsys, formula, column, says):
    for cmd in COMMANDS:
        code, out, err = run(capsys, cmd[0], formula, *cmd[1:])
        lines = err.splitlines()
        assert code == 2 and out == "", (cmd, err)
        assert lines[0].startswith(f"mitlkit: error: formula, column {column}: ") and says in lines[0], (cmd, err)
        assert lines[2] == "  " + " " * (column - 1) + "^" and "Traceback" not in err


@pytest.mark.parametrize("formula", ["F[0,1e12] green", "F[999999999999,1e12] green", "G[0,1e-6] green",
                                     "G (green -> F[999999999999.999999,1e12] !green)", "green U[1/999999,1) green"])
def test_constants_at_the_bounds_work_or_stop_at_a_budget(capsys, formula):
    for cmd in COMMANDS:
        code, _, err = run(capsys, cmd[0], formula, *cmd[1:])
        assert code in (0, 1, 2) and "Traceback" not in err, (cmd, err)
        if code == 2:  # a budget or an export's own limit, said in one line
            assert len(err.splitlines()) == 1 and any(w in err for w in (
                "budget", "TChecker and UPPAAL", "groups of pending")), (cmd, err)
        else:
            assert err == "", (cmd, err)


def test_exact_answers_at_the_finest_time_scale(capsys):
    # green at 0 only (word r1: green at 0, 3, 6, ...; nothing at 1, 4, ...): 1e-6 after 0 nothing happens
    assert run(capsys, "eval", "F[0,1e-6] green", "--word", WORD)[0] == 0
    assert run(capsys, "eval", "F(0,1e-6] green", "--word", WORD)[0] == 1
    assert run(capsys, "eval", "F(0,1e-6] green", "--word", WORD, "--engine", "automaton")[0] == 1
    # the paper's Fig. 1: s0 (green) at 0 and next at 3 at the earliest (1 + 2)
    assert run(capsys, "check", "--wts", WTS, "F(2.999999,3] green", "--least-time")[0] == 0
    assert run(capsys, "check", "--wts", WTS, "F(0,2.999999] green", "--least-time")[0] == 1


@pytest.mark.parametrize("entry, key, says", [
    ({"shift": 1e13}, "shift", "MAX_MAGNITUDE"),
    ({"shift": 10 ** 13}, "shift", "MAX_MAGNITUDE"),
    ({"shift": "1e-300"}, "shift", "about 10^300 clock ticks"),
    ({"loop": [[1e-300, ["green"]]]}, "loop[0][0]", "clock ticks"),
    ({"prefix": [["-1e999", []]]}, "prefix[0][0]", "MAX_MAGNITUDE"),
])
def test_word_numbers_are_bounded(capsys, tmp_path, entry, key, says):
    word = {"prefix": [], "loop": [[0, ["green"]], [1, []]], "shift": 3} | entry
    p = tmp_path / "w.json"
    p.write_text(json.dumps(word))
    for engine in ("semantics", "automaton"):
        code, _, err = run(capsys, "eval", "F green", "--word", p, "--engine", engine)
        assert code == 2 and err.startswith(f"mitlkit: error: {p}") and f"{key}: " in err and says in err, err
        assert len(err.splitlines()) == 1


@pytest.mark.parametrize("weight, says", [(10 ** 13, "MAX_MAGNITUDE"), (1e-7, "10,000,000 clock ticks"),
                                          ("1/1000001", "1,000,001 clock ticks"), (1e300, "MAX_MAGNITUDE")])
def test_wts_weights_are_bounded(capsys, tmp_path, weight, says):
    obj = json.loads(open(WTS).read())
    obj["transitions"][1]["weight"] = weight
    p = tmp_path / "t.json"
    p.write_text(json.dumps(obj))
    code, _, err = run(capsys, "check", "--wts", p, "F green")
    assert code == 2 and "transitions[1].weight" in err and says in err and len(err.splitlines()) == 1, err


def test_the_time_scale_of_weights_and_formula_together_is_bounded(capsys, tmp_path):
    obj = json.loads(open(WTS).read())
    for t in obj["transitions"]:
        t["weight"] = 1
    obj["transitions"][1]["weight"] = "1/999983"  # a prime; the formula's 1/999979 another
    p = tmp_path / "t.json"
    p.write_text(json.dumps(obj))
    assert run(capsys, "check", "--wts", p, "F[0,1/999983] green")[0] == 0
    code, _, err = run(capsys, "check", "--wts", p, "F[0,1/999979] green")
    assert code == 2 and err.startswith(f"mitlkit: error: {p}: its weights and the formula's interval ends need "
                                        "about 10^11 clock ticks per time unit") and "MAX_TIME_SCALE" in err


@pytest.mark.parametrize("formula, says", [("F[0,1e999] p", "MAX_MAGNITUDE"), ("F[0,1e-300] p", "clock ticks")])
def test_scenario_formulas_are_bounded(capsys, tmp_path, formula, says):
    text = TINY.read_text()
    old = next(line for line in text.splitlines() if line.startswith("formula"))
    p = tmp_path / "s.toml"
    p.write_text(text.replace(old, f'formula = "{formula}"', 1))
    for argv in (["abstract", p], ["plan", p, "-o", tmp_path / "out", "--no-progress"]):
        code, _, err = run(capsys, *argv)
        assert code == 2 and "agents[0].formula" in err and says in err and "Traceback" not in err, err
        assert not (tmp_path / "out").exists()


def test_eval_budgets_stop_the_automaton_engine(capsys):
    code, _, err = run(capsys, "eval", "F[0,1e12] green", "--word", WORD, "--engine", "automaton",
                       "--max-states", "5000")
    assert code == 2 and "more than 5000 configurations" in err and "statistics:" in err
    code, _, err = run(capsys, "eval", "F green", "--word", WORD, "--max-states", "5")
    assert code == 2 and err.startswith("mitlkit: error: --max-states: budgets the automaton engine only")


def test_a_number_past_the_magnitude_bound_gets_one_reason_in_formulas_wts_and_scenarios(capsys, tmp_path):
    """The same bound, worded once: a scenario's d_max used to say "numbers up to 1e+12 in magnitude"."""
    reason = "is too large: numbers of magnitude at most 10^12 (MAX_MAGNITUDE) are supported"
    sc = tmp_path / "s.toml"
    sc.write_text((EXAMPLES / "tiny.toml").read_text().replace("d_max = 0.5", "d_max = 1e300"))
    wts = json.loads((EXAMPLES / "wts_example.json").read_text())
    wts["transitions"][0]["weight"] = 1e300
    (tmp_path / "w.json").write_text(json.dumps(wts))
    for argv, shown in ((["plan", str(sc), "-o", str(tmp_path / "o"), "--no-progress"], "1e+300"),
                        (["sat", "F[1e300,2e300] p"], "1e300"),
                        (["check", "--wts", str(tmp_path / "w.json"), "F[0,1] green"], "1e+300")):
        assert main(argv) == 2
        assert f"{shown} {reason}" in capsys.readouterr().err
