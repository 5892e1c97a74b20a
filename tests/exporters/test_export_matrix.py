"""The export matrix: every exportable kind (`mitlkit.exporters.KINDS`) in every format, from Python
and from the command line where it offers the kind, each cell read back by the independent
checkers of conftest.py (and by TChecker's `tck-syntax` when it is present)."""
from __future__ import annotations

import json
import subprocess

import pytest

from mitlkit.automata.compile import compile_tba
from mitlkit.automata.network import compile_network
from mitlkit.cli import main
from mitlkit.exporters import EXPORTERS, FORMATS, KINDS, export_text, kind_of
from mitlkit.exporters.json import load_tba, load_wts
from mitlkit.logic.parser import parse
from mitlkit.systems.product import BuchiWTS
from mitlkit.systems.wts import WTS
from tests.support.paths import EXAMPLES, WTS_EXAMPLE, tchecker_bin

FORMULA = "G (green -> F[1,3] !green)"
BIN = tchecker_bin()


def values() -> dict:
    """One value of each kind, built from the paper's Fig. 1 WTS and one formula."""
    wts = WTS.load(WTS_EXAMPLE)
    tba = compile_tba(parse(FORMULA))
    return {"tba": tba, "components": compile_network(parse(FORMULA)), "wts": wts,
            "buchi": BuchiWTS(wts, compile_tba(parse("F[2,5] green"))).explore(), "agent_network": (wts, tba)}


def automata(kind: str, obj) -> list[tuple[str, int]]:
    """(name, number of states) of each graph the export of `obj` draws, in order."""
    if kind == "tba":
        return [(obj.name, len(obj.locations))]
    if kind == "components":
        return [(c.name, len(c.locations)) for c in obj.components]
    if kind in ("wts", "buchi"):
        return [(obj.name, len(obj.states))]
    wts, tba = obj
    return [(wts.name, len(wts.states)), (tba.name, len(tba.locations))]


def tck_syntax(text: str, tmp_path) -> None:
    if BIN is not None:
        path = tmp_path / "export.tck"
        path.write_text(text, encoding="utf-8")
        out = subprocess.run([str(BIN / "tck-syntax"), "-c", str(path)], capture_output=True, text=True, timeout=60)
        assert out.returncode == 0, out.stdout + out.stderr


def check_cell(kind: str, obj, fmt: str, text: str, checks, tmp_path) -> None:
    """`text`, the export of `obj` in `fmt`, is well-formed and draws every graph of `obj` whole."""
    graphs = automata(kind, obj)
    names = [n for n, _ in graphs]
    with_env = kind in ("tba", "components")  # the letter process of automata without a system
    if fmt == "uppaal":  # names are the tools' identifiers (a TBA named "A" becomes "A_1"): in order
        doc = checks.check_uppaal(text)
        assert len(doc.system) == len(names) + with_env and (doc.system[0] == "Env") == with_env
        assert doc.queries
    elif fmt == "tchecker":
        doc = checks.parse_tchecker(text)
        procs = [p for p in doc.processes if p not in ("Env", "Div")]
        assert len(procs) == len(graphs) and ("Env" in doc.processes) == with_env
        for p, (name, n) in zip(procs, graphs):
            assert len(doc.processes[p].locations) >= n, name  # at least the states (plus committed helpers)
        tck_syntax(text, tmp_path)
    elif fmt == "dot":
        doc = checks.check_dot(text)
        assert len(doc.nodes) == sum(n for _, n in graphs) + len(graphs)  # the states and one start marker each
    else:
        doc = json.loads(text)
        assert doc["kind"] == {"tba": "tba", "components": "tba_network", "wts": "wts", "buchi": "buchi_wts",
                               "agent_network": "network"}[kind]
        if kind == "tba":
            assert load_tba(doc) == obj
        elif kind == "wts":
            assert load_wts(doc) == obj
        elif kind == "components":
            assert [c["name"] for c in doc["components"]] == names
            assert [load_tba(c) for c in doc["components"]] == list(obj.components)
        elif kind == "buchi":
            assert len(doc["states"]) == len(obj.states)
        else:
            assert [a["name"] for a in doc["agents"]] == [obj[0].name]


def test_the_table_covers_every_kind_and_format():
    assert set(EXPORTERS) == {(k, f) for k in KINDS for f in FORMATS}
    assert {kind_of(v) for v in values().values()} == set(KINDS)
    assert list(values()) == list(KINDS)


@pytest.mark.parametrize("fmt", FORMATS)
@pytest.mark.parametrize("kind", KINDS)
def test_every_kind_exports_to_every_format(kind, fmt, checks, tmp_path):
    obj = values()[kind]
    assert kind_of(obj) == kind
    check_cell(kind, obj, fmt, export_text(obj, fmt), checks, tmp_path)


@pytest.mark.parametrize("fmt", FORMATS)
def test_compile_exports_the_components_and_the_flat_tba(fmt, capsys, checks, tmp_path):
    """`mitlkit compile --to FMT` writes the network of components, `--flat` the TBA: the Python exports."""
    for flat, kind in ((False, "components"), (True, "tba")):
        assert main(["compile", FORMULA, "--to", fmt] + (["--flat"] if flat else [])) == 0
        text = capsys.readouterr().out
        obj = values()[kind]
        assert text == export_text(obj, fmt)
        check_cell(kind, obj, fmt, text, checks, tmp_path)


@pytest.mark.parametrize("fmt", FORMATS)
def test_check_exports_the_buchi_wts(fmt, capsys, checks, tmp_path):
    out = tmp_path / f"product.{fmt}"
    assert main(["check", "--wts", str(WTS_EXAMPLE), "F[2,5] green", "--flat", "--to", fmt, "-o", str(out)]) == 0
    capsys.readouterr()
    text = out.read_text(encoding="utf-8")
    assert text == export_text(values()["buchi"], fmt)
    check_cell("buchi", values()["buchi"], fmt, text, checks, tmp_path)


@pytest.mark.parametrize("fmt", FORMATS)
def test_abstract_exports_the_agents_wts(fmt, capsys, checks, tmp_path):
    out = tmp_path / "wts"
    assert main(["abstract", str(EXAMPLES / "tiny.toml"), "--steps", "2", "--to", fmt, "-o", str(out)]) == 0
    capsys.readouterr()
    files = sorted(out.iterdir())
    assert [f.name for f in files] == [f"tiny_a{i}{f.suffix}" for i, f in zip((1, 2, 3), files)]
    for f in files:
        text = f.read_text(encoding="utf-8")
        wts = load_wts(json.loads(text)) if fmt == "json" else None
        if wts is not None:
            check_cell("wts", wts, fmt, text, checks, tmp_path)
        elif fmt == "tchecker":
            tck_syntax(text, tmp_path)
            assert len(checks.parse_tchecker(text).processes) == 1
        elif fmt == "uppaal":
            assert len(checks.check_uppaal(text).system) == 1
        else:
            assert checks.check_dot(text).edges


def test_plan_exports_the_agent_network(capsys, checks, tmp_path):
    out = tmp_path / "plan"
    argv = ["plan", str(EXAMPLES / "tiny.toml"), "-o", str(out), "--mode", "horizon", "--horizon", "1"] + [a for fmt in FORMATS for a in ("--to", fmt)]
    assert main(argv) == 0
    capsys.readouterr()
    doc = json.loads((out / "product.json").read_text(encoding="utf-8"))
    agents = [a["name"] for a in doc["agents"]]
    assert doc["kind"] == "network" and agents == ["a1", "a2", "a3"]
    uppaal = checks.check_uppaal((out / "product.xml").read_text(encoding="utf-8"))
    assert set(agents) <= set(uppaal.system)
    tck = (out / "product.tck").read_text(encoding="utf-8")
    assert set(agents) <= set(checks.parse_tchecker(tck).processes)
    tck_syntax(tck, tmp_path)
    assert checks.check_dot((out / "product.dot").read_text(encoding="utf-8")).edges
