"""`mitlkit compile` and `mitlkit eval --engine automaton` through `mitlkit.cli.main` (exit codes, output)."""
from __future__ import annotations

import json
import random
from fractions import Fraction as Fr

import pytest

from mitlkit.automata.tba import ClockConstraint as C
from mitlkit.automata.tba import Edge, TimedBuchiAutomaton
from mitlkit.cli import main
from mitlkit.automata.compile import compile_tba as _compile_tba
from mitlkit.commands.compile import COMPILE_FORMATS, listing
from tests.support.generate import random_lasso_word
from mitlkit.logic.parser import parse
from mitlkit.logic.semantics import evaluate
from tests.support.paths import WTS_EXAMPLE


@pytest.fixture(scope="module")
def compile_tba():
    return _compile_tba


# -- without the compiler: bad input and the text listing ----------------------------------------

@pytest.mark.parametrize("text,column", [
    ("F[1,2 p", 7),       # missing bracket: the column of `p`
    ("F[2,1] p", 2),      # empty interval: the column of `[`
    ("F[1,1] p", 2),      # punctual interval
    ("p &&", 5),          # unexpected end
    ("p $ q", 3),         # unexpected character
])
def test_bad_formula_exits_2_naming_the_column(capsys, text, column):
    assert main(["compile", text]) == 2
    out, err = capsys.readouterr()
    assert out == ""
    first = err.splitlines()[0]
    assert first.startswith("mitlkit: error: ") and f"column {column}" in first, err
    assert "Traceback" not in err


def test_unknown_format_is_a_usage_error(capsys):
    with pytest.raises(SystemExit) as e:
        main(["compile", "F p", "--to", "pdf"])
    assert e.value.code == 2
    assert "invalid choice" in capsys.readouterr().err


def test_formats_start_with_text():
    fs = COMPILE_FORMATS
    assert fs[0] == "text" and len(set(fs)) == len(fs)


def test_listing_of_the_paper_example():
    edges = [
        Edge("q0", "q0", constraints=(C("c", "<=", 2),)),
        Edge("q0", "q1", positive={"green"}, constraints=(C("c", ">=", 1), C("c", "<=", 2)), resets={"c"}),
        Edge("q0", "q2", constraints=(C("c", ">", 2),), resets={"c"}),
        Edge("q1", "q1", resets={"c"}),
        Edge("q2", "q2", negative={"green"}, resets={"c"}),
    ]
    a = TimedBuchiAutomaton(("q0", "q1", "q2"), frozenset({"q0"}), ("c",), tuple(edges), frozenset({"green"}),
                            (frozenset({"q1"}),), (("q2", (C("c", "<", Fr(1, 2)),)),), name="A")
    text = listing(a, "F[1,2] green").splitlines()
    assert text[0] == "TBA A for F[1,2] green"
    assert "locations (3): q0, q1, q2" in text
    assert "initial: q0" in text and "clocks (1): c" in text
    assert "  F0: {q1}" in text
    assert "  q2: c < 1/2" in text
    assert "  q0 -> q1  letter: green  clocks: c <= 2 && c >= 1  reset {c}" in text
    assert "  q2 -> q2  letter: !green  clocks: true  reset {c}" in text
    assert "  q0 -> q0  letter: true  clocks: c <= 2" in text
    safety = TimedBuchiAutomaton(("a",), frozenset({"a"}), (), (Edge("a", "a"),))
    assert "acceptance: none (safety: every infinite run accepts)" in listing(safety)


# -- with the compiler --------------------------------------------------------------------------------

def test_compile_text(capsys, compile_tba):
    assert main(["compile", "F[1,2] green"]) == 0
    out, err = capsys.readouterr()
    tba = compile_tba(parse("F[1,2] green"))
    assert out == listing(tba, "F[1,2] green")
    assert f"locations ({len(tba.locations)}):" in out and err == ""


def test_compile_stats(capsys, compile_tba):
    assert main(["compile", "G (p -> F[1,2] q)", "--stats"]) == 0
    out, err = capsys.readouterr()
    s = compile_tba(parse("G (p -> F[1,2] q)")).stats()
    stats = dict(line.split(": ", 1) for line in err.splitlines())
    assert int(stats["locations"]) == s["locations"] and int(stats["edges"]) == s["edges"]
    assert int(stats["clocks"]) == s["clocks"] and stats["largest constant"] == "2"
    assert stats["compile time"].endswith(" ms") and float(stats["compile time"][:-3]) >= 0
    assert out.startswith("TBA ")


def test_compile_output_file(tmp_path, capsys, compile_tba):
    target = tmp_path / "a.txt"
    assert main(["compile", "p U[0,3] q", "-o", str(target)]) == 0
    assert capsys.readouterr().out == ""
    assert target.read_text() == listing(compile_tba(parse("p U[0,3] q")), "p U[0,3] q")
    assert [p.name for p in tmp_path.iterdir()] == ["a.txt"]  # no temporary file left behind


def test_compile_output_to_missing_directory(tmp_path, capsys, compile_tba):
    target = tmp_path / "missing" / "a.txt"
    assert main(["compile", "F p", "-o", str(target)]) == 2
    err = capsys.readouterr().err
    assert len(err.splitlines()) == 1 and str(target) in err
    assert not target.exists()


@pytest.mark.parametrize("fmt", [f for f in COMPILE_FORMATS if f != "text"])
def test_compile_to_exporter_formats(tmp_path, capsys, compile_tba, fmt):
    from mitlkit.exporters import export_text

    tba = compile_tba(parse("G (p -> F[1/2,2] q)"))
    assert main(["compile", "G (p -> F[1/2,2] q)", "--to", fmt, "--flat"]) == 0
    out = capsys.readouterr().out
    assert out == export_text(tba, fmt)
    if fmt == "json":
        json.loads(out)
    target = tmp_path / f"a.{fmt}"
    assert main(["compile", "G (p -> F[1/2,2] q)", "--to", fmt, "--flat", "-o", str(target)]) == 0
    assert target.read_text() == out


# -- eval --engine automaton ------------------------------------------------------------------------

def _word_file(tmp_path, name, word) -> str:
    p = tmp_path / name
    p.write_text(json.dumps(word.to_json()))
    return str(p)


def test_eval_automaton_engine_agrees_with_semantics(tmp_path, capsys, compile_tba):
    rng = random.Random(5)
    verdicts = set()
    for n, text in enumerate(["F[1,2] p", "G (p -> F[0,2] q)", "p U(1/2,3] q", "X[1,2] q", "G F p"]):
        for k in range(6):
            w = random_lasso_word(rng, ("p", "q"))
            path = _word_file(tmp_path, f"w{n}_{k}.json", w)
            expected = evaluate(parse(text), w)
            code = main(["eval", text, "--word", path, "--engine", "automaton"])
            out = capsys.readouterr().out.strip()
            assert code == (0 if expected else 1), (text, w.to_json())
            assert out == ("satisfied" if expected else "not satisfied")
            assert code == main(["eval", text, "--word", path])
            capsys.readouterr()
            verdicts.add(expected)
    assert verdicts == {True, False}


def test_eval_automaton_engine_rejects_other_positions(tmp_path, capsys, compile_tba):
    path = _word_file(tmp_path, "w.json", random_lasso_word(random.Random(1)))
    assert main(["eval", "F p", "--word", path, "--engine", "automaton", "--position", "1"]) == 2
    assert "--position" in capsys.readouterr().err


@pytest.mark.parametrize("formula,word,expected", [
    ("F[2,5] green", "word_r1.json", 0),   # green at 0, 3, 6, ...: 3 lies in [2,5]
    ("F[2,5] green", "word_r2.json", 0),   # green at 0, 5, 10, ...: 5 lies in [2,5]
    ("F[2,5) green", "word_r2.json", 1),   # ... but not in [2,5)
    ("G (green -> F[1,2] !green)", "word_r1.json", 0),
])
def test_eval_automaton_engine_on_the_paper_runs(capsys, compile_tba, formula, word, expected):
    from importlib import resources

    with resources.as_file(resources.files("mitlkit.examples").joinpath(word)) as path:
        assert main(["eval", formula, "--word", str(path), "--engine", "automaton"]) == expected
        assert main(["eval", formula, "--word", str(path)]) == expected


def test_non_zeno_gadget_for_tchecker(tmp_path, capsys):
    plain, gadget = tmp_path / "a.tck", tmp_path / "b.tck"
    assert main(["compile", "G F[0,1] p", "--to", "tchecker", "-o", str(plain)]) == 0
    assert main(["compile", "G F[0,1] p", "--to", "tchecker", "--non-zeno", "-o", str(gadget)]) == 0
    # a formula's TChecker export always demands time divergence (its header's check is exact); the flag is kept
    assert "progress_U1_c" in gadget.read_text() and plain.read_text() == gadget.read_text()
    flat = tmp_path / "flat.tck"
    assert main(["compile", "G F[0,1] p", "--to", "tchecker", "--flat", "-o", str(flat)]) == 0
    assert "nonzeno" in flat.read_text()
    assert main(["compile", "F p", "--to", "dot", "--non-zeno"]) == 2
    assert "--non-zeno" in capsys.readouterr().err


def test_check_non_zeno_export(tmp_path, capsys):
    wts = str(WTS_EXAMPLE)
    out = tmp_path / "p.tck"
    assert main(["check", "--wts", wts, "F[2,5] green", "--to", "tchecker", "--non-zeno", "-o", str(out)]) == 0
    assert "nonzeno" in out.read_text()
    assert main(["check", "--wts", wts, "F[2,5] green", "--to", "dot", "--non-zeno", "-o", str(out)]) == 2
