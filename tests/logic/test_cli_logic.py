"""`mitlkit parse` and `mitlkit eval`: outputs and exit codes."""
import json

import pytest

from mitlkit.cli import main

R1 = {"prefix": [], "loop": [[0, ["green"]], [1, []]], "shift": 3}
R2 = {"prefix": [], "loop": [[0, ["green"]], [1, []], ["5/2", []], [3, []]], "shift": 5}


@pytest.fixture
def words(tmp_path):
    paths = {}
    for name, obj in {"r1": R1, "r2": R2}.items():
        p = tmp_path / f"{name}.json"
        p.write_text(json.dumps(obj))
        paths[name] = str(p)
    return paths


def test_parse_prints_back(capsys):
    assert main(["parse", "G[0,5] (p -> F[1,2] q)"]) == 0
    assert capsys.readouterr().out.strip() == "G[0,5] (p -> F[1,2] q)"


def test_parse_nnf_and_json(capsys):
    assert main(["parse", "--nnf", "!F[1,2] p"]) == 0
    assert capsys.readouterr().out.strip() == "false R[1,2] !p"
    assert main(["parse", "--json", "F[1/2,1) p"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["tree"]["interval"] == {"lo": "1/2", "hi": 1, "lo_closed": True, "hi_closed": False}
    assert out["denominator_lcm"] == 2


@pytest.mark.parametrize("formula, column", [("F[2,1] p", 2), ("F[1,2 p", 7)])
def test_parse_errors_exit_2_with_caret(capsys, formula, column):
    assert main(["parse", formula]) == 2
    err = capsys.readouterr().err.splitlines()
    assert err[0].startswith("mitlkit: error: formula, column") and "Traceback" not in "".join(err)
    assert err[2].index("^") == err[1].index(formula) + column - 1


def test_eval_paper_runs(capsys, words):
    assert main(["eval", "F[2,5] green", "--word", words["r1"]]) == 0
    assert main(["eval", "G[0,5] green", "--word", words["r2"]]) == 1
    assert main(["eval", "F[1,2] green", "--word", words["r1"], "--position", "1"]) == 0
    out = capsys.readouterr().out.split()
    assert out[0] == "satisfied"


def test_eval_bad_inputs(capsys, words, tmp_path):
    assert main(["eval", "F p", "--word", str(tmp_path / "nope.json")]) == 2
    assert "nope.json" in capsys.readouterr().err
    bad = tmp_path / "bad.json"
    bad.write_text('{"loop": [[0, []]], "shift": 0}')
    assert main(["eval", "F p", "--word", str(bad)]) == 2
    assert "bad.json: shift" in capsys.readouterr().err
    assert main(["eval", "F p", "--word", words["r1"], "--position", "-1"]) == 2
    with pytest.raises(SystemExit) as info:
        main(["eval", "F p"])
    assert info.value.code == 2
