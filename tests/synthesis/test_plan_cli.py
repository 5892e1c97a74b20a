"""`mitlkit plan`: default example, outputs in DIR, exit codes 0 / 1 / 2."""
from __future__ import annotations

import json
from mitlkit.datafiles import tomllib

import pytest

from mitlkit.cli import main
from mitlkit.logic.parser import parse
from mitlkit.logic.semantics import evaluate
from mitlkit.logic.words import LassoWord
from tests.support.paths import EXAMPLES


def _toml(d: dict) -> str:
    """A minimal TOML writer for scenario dicts (tables, arrays of tables, lists, numbers, strings)."""
    out, tables = [], []

    def val(v):
        if isinstance(v, str):
            return json.dumps(v)
        if isinstance(v, bool):
            return "true" if v else "false"
        if isinstance(v, list):
            return "[" + ", ".join(val(x) for x in v) + "]"
        return repr(v)

    for k, v in d.items():
        if isinstance(v, dict) or (isinstance(v, list) and v and isinstance(v[0], dict)):
            tables.append((k, v))
        else:
            out.append(f"{k} = {val(v)}")
    for k, v in tables:
        if isinstance(v, list):
            for item in v:
                out.append(f"[[{k}]]")
                out.extend(f"{a} = {val(b)}" for a, b in item.items())
        else:
            simple = {a: b for a, b in v.items() if not isinstance(b, dict)}
            if simple:
                out.append(f"[{k}]")
                out.extend(f"{a} = {val(b)}" for a, b in simple.items())
            for a, b in v.items():
                if isinstance(b, dict):
                    out.append(f"[{k}.{a}]")
                    out.extend(f"{x} = {val(y)}" for x, y in b.items())
    return "\n".join(out) + "\n"


@pytest.mark.slow
def test_default_is_paper_example_1_into_mitlkit_out(tmp_path, monkeypatch, capsys):
    """The README's main job: the bundled Example 1 plans, and its simulation passes every check."""
    monkeypatch.chdir(tmp_path)
    assert main(["plan", "--no-progress", "--simulate", "--plot", "mitlkit-out/plan.png"]) == 0
    assert (tmp_path / "mitlkit-out" / "plan.png").stat().st_size > 10_000
    plan = json.loads((tmp_path / "mitlkit-out" / "plan.json").read_text())
    assert plan["scenario"] == "example1" and plan["found"]
    assert (tmp_path / "mitlkit-out" / "summary.txt").read_text() in capsys.readouterr().out
    for a in plan["agents"]:
        assert evaluate(parse(a["formula"]), LassoWord.from_json(a["word"]))
        word_file = tmp_path / f"{a['name']}.json"
        word_file.write_text(json.dumps(a["word"]))
        assert main(["eval", a["formula"], "--word", str(word_file)]) == 0  # the word file format of README.md, section Files
        assert main(["eval", f"!({a['formula']})", "--word", str(word_file)]) == 1


@pytest.mark.slow
def test_output_dir_and_product_export(tmp_path):
    out = tmp_path / "deep" / "out"
    assert main(["plan", str(EXAMPLES / "example1_lambda014.toml"), "-o", str(out), "--to", "tchecker",
                 "--no-progress"]) == 0
    assert (out / "plan.json").is_file() and (out / "summary.txt").is_file()
    lines = (out / "product.tck").read_text().splitlines()
    assert "system:example1_lambda014_product" in lines
    assert {"process:a1", "process:a2", "process:a3"} <= set(lines)
    assert any(line.startswith("edge:") for line in lines)
    assert not list(out.glob(".*.tmp"))


@pytest.mark.slow
def test_simulate_and_plot(tmp_path):
    out = tmp_path / "o"
    assert main(["plan", str(EXAMPLES / "tiny.toml"), "-o", str(out), "--simulate", "--plot", str(out / "p.png"),
                 "--no-progress"]) == 0
    sim = json.loads((out / "simulation.json").read_text())
    assert sim["ok"] is True and sim["scenario"] == "tiny" and sim["checks"] > 0
    assert (out / "p.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "simulation" in (out / "summary.txt").read_text()


def test_no_plan_exits_1_and_names_the_agent(tmp_path, capsys):
    d = tomllib.loads((EXAMPLES / "tiny.toml").read_text())
    d["services"]["far"] = {"lower": [3.5, 3.5], "upper": [4.0, 4.0]}
    d["agents"][2]["services"] = ["r", "far"]
    d["agents"][2]["formula"] = "F[0.1,0.4] far"
    path = tmp_path / "far.toml"
    path.write_text(_toml(d))
    assert main(["plan", str(path), "-o", str(tmp_path / "o"), "--no-progress"]) == 1
    out = capsys.readouterr().out
    assert "NO PLAN" in out and "a3" in out
    plan = json.loads((tmp_path / "o" / "plan.json").read_text())
    assert plan["found"] is False and plan["unmet_alone"] == ["a3"]


@pytest.mark.parametrize("args, says", [
    (["plan", "does-not-exist.toml"], "does-not-exist.toml"),
    (["plan", "TINY", "--max-states", "0"], "--max-states"),
    (["plan", "TINY", "--max-states", "4"], "4"),
    (["plan", "TINY", "--plot", "x.png"], "--simulate"),
    (["plan", "BADKEY"], "speed"),
])
def test_bad_input_exits_2_without_outputs(tmp_path, monkeypatch, capsys, args, says):
    monkeypatch.chdir(tmp_path)
    d = tomllib.loads((EXAMPLES / "tiny.toml").read_text())
    d["speed"] = 3
    (tmp_path / "bad.toml").write_text(_toml(d))
    args = [{"BADKEY": "bad.toml", "TINY": str(EXAMPLES / "tiny.toml")}.get(a, a) for a in args]
    assert main(args + ["--no-progress"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("mitlkit: error:") and len(err.strip().splitlines()) == 1
    assert says in err
    assert not (tmp_path / "mitlkit-out").exists()


    assert err.startswith("mitlkit: error:") and len(err.strip().splitlines()) == 1
    assert says in err
    assert not (tmp_path / "mitlkit-out").exists()


@pytest.mark.slow
def test_patrol_plans_simulates_and_plots(tmp_path, capsys):
    """The README's patrol command: a lasso plan, K = 3 periods simulated and checked, and a picture
    (its reachable cells are the time-invariant cover: the exact layers of a 40-step run are
    beyond any budget, and drawing them made the command exit 2)."""
    png = tmp_path / "patrol.png"
    assert main(["plan", str(EXAMPLES / "patrol.toml"), "-o", str(tmp_path), "--simulate", "--plot", str(png)]) == 0
    out = capsys.readouterr().out
    assert "wts-cycle" in out and "all checks passed" in out
    assert png.stat().st_size > 10_000
    assert json.loads((tmp_path / "plan.json").read_text())["loop"]["kind"] == "wts-cycle"


def test_an_export_that_does_not_fit_keeps_the_plan_and_exits_3(tmp_path, capsys):
    """The plan is written first; the failed export is named in one line with exit 3 (not 2)."""
    text = (EXAMPLES / "tiny.toml").read_text().replace('"F[0.1,0.4] p"', '"F[0.1,0.4] p || G[0,200000000] p"')
    sc = tmp_path / "big_constant.toml"
    sc.write_text(text)
    out = tmp_path / "out"
    code = main(["plan", str(sc), "-o", str(out), "--to", "dot", "--to", "tchecker", "--no-progress"])
    captured = capsys.readouterr()
    assert code == 3
    plan = json.loads((out / "plan.json").read_text())
    assert plan["found"] is True and (out / "summary.txt").is_file() and (out / "product.dot").is_file()
    assert not (out / "product.tck").exists()
    err = captured.err.strip()
    assert "\n" not in err and "the plan was written" in err and str(out / "plan.json") in err
    assert "export to tchecker failed" in err and "200000000" in err
