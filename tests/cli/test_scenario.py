"""Scenario loading and validation: every bad case names its key."""
from __future__ import annotations

import copy
from fractions import Fraction
from importlib import resources

import pytest

import mitlkit
from mitlkit.errors import InputError
from mitlkit.scenario import scenario_from_dict

BASE = {
    "name": "t", "dimension": 2, "v_max": 2.0, "lambda": 0.2, "d_max": 0.5, "dt": 0.1, "horizon": 3,
    "workspace": {"lower": [0, 0], "upper": [4, 4]},
    "agents": [
        {"name": "a", "position": [1, 1], "services": ["p"], "formula": "F[0,1] p"},
        {"name": "b", "position": [2, 2], "services": ["q"], "formula": "G[0,1] !q"},
        {"name": "c", "position": [3, 3], "services": ["r"], "formula": "F r"},
    ],
    "services": {"p": {"lower": [0, 0], "upper": [1, 1]}, "q": {"lower": [1, 1], "upper": [2, 2]},
                 "r": {"lower": [3, 3], "upper": [4, 4]}},
    "graph": {"edges": [["a", "b"], [1, 2]]},
}


def doc(**changes):
    d = copy.deepcopy(BASE)
    for path, value in changes.items():
        cur = d
        keys = path.split("__")
        for k in keys[:-1]:
            cur = cur[int(k)] if k.isdigit() else cur[k]
        last = keys[-1]
        if value is KeyError:
            del cur[last]
        elif isinstance(cur, list):
            cur[int(last)] = value
        else:
            cur[last] = value
    return d


def error_of(d) -> InputError:
    with pytest.raises(InputError) as e:
        scenario_from_dict(d, source="example.toml")
    return e.value


def test_valid_scenario_fields():
    s = scenario_from_dict(BASE, source="example.toml")
    assert s.N == 3 and s.dimension == 2
    assert s.dt == Fraction(1, 10)
    assert s.edges == ((0, 1), (1, 2))
    assert s.neighbours(1) == (0, 2) and s.neighbours(0) == (1,)
    assert s.agents[1].formula == mitlkit.parse("G[0,1] !q")
    with pytest.raises(Exception):
        s.v_max = 3.0  # frozen


@pytest.mark.parametrize("changes, key, words", [
    ({"graph__edges": [["a", "b"]]}, "graph.edges", "disconnected"),
    ({"agents__1__services": ["q", "p"]}, "agents[1].services", "also a service"),
    ({"agents__2__formula": "F[0,1] p"}, "agents[2].formula", "not a service"),
    ({"agents__2__formula": "F[0,1 r"}, "agents[2].formula", "column"),
    ({"agents__2__position": [5, 1]}, "agents[2].position", "outside the workspace"),
    ({"agents__0__position": [1, 1, 1]}, "agents[0].position", "2 numbers"),
    ({"lambda": 1.0}, "lambda", "(0, 1)"),
    ({"lambda": 0}, "lambda", "(0, 1)"),
    ({"v_max": 0}, "v_max", "positive"),
    ({"d_max": -1}, "d_max", "positive"),
    ({"dt": 0}, "dt", "positive"),
    ({"horizon": 0}, "horizon", "positive"),
    ({"R_bar": -2.0}, "R_bar", "positive"),
    ({"colour": "red"}, "colour", "unknown key"),
    ({"agents__0__speed": 3}, "agents[0].speed", "unknown key"),
    ({"services__p__radius": 1}, "services.p.radius", "unknown key"),
    ({"services__p__upper": [0, 1]}, "services.p.upper[0]", "must exceed"),
    ({"services__p": {"lower": [5, 5], "upper": [6, 6]}}, "services.p", "workspace"),
    ({"agents__0__services": ["z"]}, "agents[0].services", "not defined"),
    ({"graph__edges": [["a", "a"], ["b", "c"]]}, "graph.edges[0]", "self-loop"),
    ({"graph__edges": [["a", "x"]]}, "graph.edges[0]", "not an agent"),
    ({"v_max": KeyError}, "v_max", "missing"),
    ({"well_posedness": "maybe"}, "well_posedness", "one of"),
    ({"dimension": 0}, "dimension", "integer"),
])
def test_bad_scenarios_name_the_key(changes, key, words):
    e = error_of(doc(**changes))
    assert e.where == f"example.toml: {key}", e.where
    assert words in e.message


def test_dimension_one_and_three():
    d = doc(dimension=1, workspace={"lower": [0], "upper": [4]},
            services={"p": {"lower": [0], "upper": [1]}, "q": {"lower": [1], "upper": [2]},
                      "r": {"lower": [3], "upper": [4]}})
    for a, x in zip(d["agents"], (1, 2, 3)):
        a["position"] = [x]
    s = scenario_from_dict(d)
    assert s.dimension == 1 and s.agents[2].position == (3.0,)


def test_bundled_examples_load():
    names = ["tiny.toml", "example1.toml", "example1_lambda014.toml", "example1_lambda021.toml",
             "example2_lambda014.toml", "example2_lambda021.toml"]
    root = resources.files("mitlkit.examples")
    for n in names:
        with resources.as_file(root.joinpath(n)) as p:
            s = mitlkit.load_scenario(p)
        assert s.dt == Fraction(1, 10) or n == "tiny.toml"
    with resources.as_file(root.joinpath("example2_lambda021.toml")) as p:
        s = mitlkit.load_scenario(p)
    assert [a.position for a in s.agents] == [(-4, 4), (0, 6), (7, 0), (4, -5)]
    assert [a.formula_text for a in s.agents] == ["F[0.2,1.0] green", "F[0.1,1.0] orange",
                                                  "F[0.5,1.5] black", "F[0.3,2.3] gray"]
    assert (s.lam, s.d_max, s.horizon) == (0.21, 0.20, 10)


def test_toml_file_errors_name_the_file(tmp_path):
    p = tmp_path / "bad.toml"
    text = resources.files("mitlkit.examples").joinpath("tiny.toml").read_text(encoding="utf-8")
    assert "v_max = 8.0" in text
    p.write_text(text.replace("v_max = 8.0", 'v_max = "fast"'), encoding="utf-8")
    with pytest.raises(InputError) as e:
        mitlkit.load_scenario(p)
    assert e.value.where == f"{p}: v_max"
    p.write_text("dimension = \n", encoding="utf-8")
    with pytest.raises(InputError) as e:
        mitlkit.load_scenario(p)
    assert "invalid TOML" in e.value.message
