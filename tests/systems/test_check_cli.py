"""`mitlkit check --wts FILE FORMULA`: verdicts, exit codes, witness output, exports and bad input."""
from __future__ import annotations

import json
import re

import pytest

from mitlkit.cli import main
from mitlkit.logic.parser import parse
from mitlkit.logic.semantics import evaluate
from mitlkit.logic.words import LassoWord
from tests.support.paths import WTS_EXAMPLE

EXAMPLE = str(WTS_EXAMPLE)


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_satisfiable_formula_exits_0_with_the_run(capsys):
    code, out, err = run(capsys, "check", "--wts", EXAMPLE, "F[2,5] green")
    assert code == 0 and err == ""
    assert out.startswith("a run satisfies F[2,5] green")
    assert "(s0,0)" in out and "loop from position" in out


def test_unsatisfiable_formula_exits_1(capsys):
    code, out, _ = run(capsys, "check", "--wts", EXAMPLE, "G[0,5] green")
    assert code == 1 and out.strip() == "no run satisfies G[0,5] green"


@pytest.mark.parametrize("order", [[], ["--fewest-steps"], ["--least-time"]])
def test_json_witness_satisfies_the_formula(capsys, order):
    code, out, _ = run(capsys, "check", "--wts", EXAMPLE, "F[2,5] green", "--json", *order)
    assert code == 0
    obj = json.loads(out)
    assert obj["satisfiable"] is True and obj["time_scale"] == 2
    word = LassoWord.from_json(obj["run"]["word"])
    assert evaluate(parse("F[2,5] green"), word)
    pos = obj["run"]["positions"]
    assert pos[0]["state"] == "s0" and pos[0]["time"] == 0
    if order == ["--least-time"]:
        # the least-time run reaches green inside [2,5] at time 3 (s0 -1-> s1 -2-> s0)
        assert [p["state"] for p in pos[:3]] == ["s0", "s1", "s0"]
    code, out, _ = run(capsys, "check", "--wts", EXAMPLE, "G[0,5] green", "--json", *order)
    obj = json.loads(out)
    assert code == 1 and obj["satisfiable"] is False and obj["formula"] == "G[0,5] green"
    assert obj["stats"]["complete"] is True and obj["stats"]["states"] >= 1


def test_witness_table(capsys):
    code, out, _ = run(capsys, "check", "--wts", EXAMPLE, "F[2,5] green", "--witness", "--fewest-steps")
    assert code == 0
    lines = out.splitlines()
    assert any(line.startswith("loop→") for line in lines)
    assert "then back to position" in out and "locations, one per component" in lines[-2]
    assert "{green}" in out and "U1 watches true U[2,5] green" in lines[-1]


def test_budget_exhaustion_exits_2_without_verdict(capsys):
    code, out, err = run(capsys, "check", "--wts", EXAMPLE, "F[2,5] green", "--max-states", "2")
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and "budget of 2 product states" in err


def test_horizons(capsys):
    assert run(capsys, "check", "--wts", EXAMPLE, "F[2,5] green", "--horizon-steps", "1")[0] == 1
    assert run(capsys, "check", "--wts", EXAMPLE, "F[2,5] green", "--horizon-time", "20")[0] == 0
    code, _, err = run(capsys, "check", "--wts", EXAMPLE, "F[2,5] green", "--horizon-time", "soon")
    assert code == 2 and "--horizon-time" in err


def test_subset_letters_flag(capsys):
    assert run(capsys, "check", "--wts", EXAMPLE, "G[0,3] !green")[0] == 1
    code, out, _ = run(capsys, "check", "--wts", EXAMPLE, "G[0,3] !green", "--subset-letters", "--json")
    assert code == 0
    obj = json.loads(out)
    chosen = LassoWord.from_json(obj["run"]["automaton_words"][0])
    assert evaluate(parse("G[0,3] !green"), chosen)


def test_export_json(capsys, tmp_path):
    target = tmp_path / "bw.json"
    code, _, _ = run(capsys, "check", "--wts", EXAMPLE, "F[2,5] green", "--to", "json", "-o", str(target))
    assert code == 0
    obj = json.loads(target.read_text())
    names = {s["name"] for s in obj["states"]}
    assert names and all(e["source"] in names and e["target"] in names for e in obj["edges"])
    assert any(n.startswith("s0|") for n in names)


def test_bad_input_exits_2_with_one_line(capsys, tmp_path):
    code, out, err = run(capsys, "check", "--wts", str(tmp_path / "missing.json"), "F[2,5] green")
    assert code == 2 and out == "" and "missing.json" in err and err.count("\n") == 1
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"states": ["a"], "initial": ["a"], "labels": {}, "transitions": [{"source": "a", "target": "a"}]}))
    code, _, err = run(capsys, "check", "--wts", str(bad), "F[2,5] green")
    assert code == 2 and "transitions[0].weight" in err and err.count("\n") == 1
    code, _, err = run(capsys, "check", "--wts", EXAMPLE, "F[2,5 green")
    assert code == 2 and "column" in err
    code, _, err = run(capsys, "check", "--wts", EXAMPLE, "F[2,5] green", "--to", "json")
    assert code == 2 and "-o" in err
    code, _, err = run(capsys, "check", "--wts", EXAMPLE, "F[2,5] green", "--max-states", "0")
    assert code == 2 and "--max-states" in err


def test_failed_export_leaves_no_file(capsys, tmp_path):
    target = tmp_path / "nodir" / "bw.json"
    code, _, err = run(capsys, "check", "--wts", EXAMPLE, "F[2,5] green", "--to", "json", "-o", str(target))
    assert code == 2 and not target.exists() and "nodir" in err
    target = tmp_path / "small.json"
    code, _, err = run(capsys, "check", "--wts", EXAMPLE, "F[2,5] green", "--to", "json", "-o", str(target), "--max-states", "3")
    assert code == 2 and not target.exists()


@pytest.mark.parametrize("fmt,marker", [("dot", "digraph"), ("uppaal", "<nta>"), ("tchecker", "system:")])
def test_export_other_formats(capsys, tmp_path, fmt, marker):
    target = tmp_path / f"bw.{fmt}"
    code, _, err = run(capsys, "check", "--wts", EXAMPLE, "F[2,5] green", "--to", fmt, "-o", str(target))
    assert code == 0, err
    text = target.read_text()
    assert marker in text and "s0" in text


def test_unknown_proposition_gets_a_note(capsys):
    code, out, err = run(capsys, "check", "--wts", EXAMPLE, "F[2,5] gren")
    assert code == 1 and "'gren' not in the WTS's ap" in err and out.startswith("no run satisfies")


def _chain(tmp_path, n: int) -> str:
    """s0 -> s1 -> ... -> s(n-1) (weight 1 each, a self-loop at the end), `goal` only at the end."""
    f = tmp_path / f"chain{n}.json"
    f.write_text(json.dumps({
        "name": f"chain{n}", "states": [f"s{i}" for i in range(n)], "initial": ["s0"], "ap": ["goal"],
        "labels": {f"s{i}": ["goal"] if i == n - 1 else [] for i in range(n)},
        "transitions": [{"source": f"s{i}", "target": f"s{min(i + 1, n - 1)}", "weight": 1} for i in range(n)],
    }))
    return str(f)


def test_a_long_witness_is_built_checked_and_printed_whole(capsys, tmp_path):
    """A witness of 3,000 positions (quadratic re-checks took seconds here): every position printed,
    times 0..n-1, the loop on the goal state; the JSON word satisfies the formula."""
    n = 3000
    chain = _chain(tmp_path, n)
    code, out, _ = run(capsys, "check", "--wts", chain, "F goal")
    assert code == 0 and f"{n} prefix + 1 cycle positions" in out  # s(n-1) entered, then its loop
    timed = out.split("timed run: ")[1].split(" ...")[0].split()
    assert timed == [f"(s{i},{i})" for i in range(n)] + [f"(s{n - 1},{n})"]
    code, out, _ = run(capsys, "check", "--wts", chain, "--json", "F[2999,3000] goal")
    obj = json.loads(out)
    states = [p["state"] for p in obj["run"]["positions"]]
    assert code == 0 and states[:n] == [f"s{i}" for i in range(n)] and set(states[n:]) <= {f"s{n - 1}"}
    assert obj["run"]["loop_start"] >= n - 1 and obj["duration"] == len(states)
    word = LassoWord.from_json(obj["run"]["word"])
    goal_times = [word.time(j) for j in range(len(states)) if "goal" in word.letter(j)]
    assert goal_times[0] == n - 1 and [word.time(j) for j in range(n)] == list(range(n))
    code, out, _ = run(capsys, "check", "--wts", chain, "--witness", f"F[0,{n - 1}) goal")
    assert code == 1
    code, out, _ = run(capsys, "check", "--wts", chain, "--witness", "G F goal")
    lines = out.splitlines()
    end = next(k for k, line in enumerate(lines) if line.startswith("      then back"))  # the legend follows
    assert code == 0 and sum("loop→" in line for line in lines) == 1 and lines[end + 1].startswith("locations")
    rows = [re.search(r"t=\s*(\S+)\s+(\S+)\s+(\S+)", line).groups() for line in lines[1:end]]
    assert rows[:n] == [(str(i), f"s{i}", "{goal}" if i == n - 1 else "∅") for i in range(n)]


def test_memory_budget_exits_2_with_one_line(capsys, tmp_path):
    chain = _chain(tmp_path, 9000)
    # a budget the process already exceeds stops before any work (the search's own stop at its budget,
    # every few thousand states, is tested in test_emptiness.py with MemoryBudget(1))
    code, out, err = run(capsys, "check", "--wts", EXAMPLE, "F[2,5] green", "--max-memory", "1K")
    assert code == 2 and out == "" and err.count("\n") == 1 and "memory budget of 1 KiB" in err
    code, out, err = run(capsys, "check", "--wts", chain, "F goal", "--max-memory", "1K")
    assert code == 2 and out == "" and err.count("\n") == 1 and "memory budget of 1 KiB" in err
    code, out, err = run(capsys, "check", "--wts", chain, "F goal", "--max-memory", "lots")
    assert code == 2 and "--max-memory" in err and err.count("\n") == 1
    code, out, _ = run(capsys, "check", "--wts", chain, "F goal", "--max-memory", "64G")
    assert code == 0
