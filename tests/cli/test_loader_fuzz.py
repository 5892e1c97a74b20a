"""Fuzz of every loader (issue 14): any input yields a value or a `MitlkitError`, never another
exception. Inputs are arbitrary JSON-like values, random mutations of valid documents (one subtree
replaced, a key dropped or added), and arbitrary bytes and text for the JSON/TOML readers."""
from __future__ import annotations

import copy
import json
import tempfile
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from mitlkit.datafiles import loads_json, loads_toml, read_data, tomllib
from mitlkit.errors import MitlkitError
from mitlkit.logic.words import LassoWord
from mitlkit.scenario import load_scenario, scenario_from_dict
from mitlkit.synthesis.plan_json import read_plan
from mitlkit.synthesis.result import Plan
from mitlkit.systems.wts import WTS
from tests.support.paths import EXAMPLES

FUZZ = settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow])

scalars = (st.none() | st.booleans() | st.integers() | st.integers(min_value=-10**4200, max_value=10**4200)
           | st.floats() | st.text(max_size=12) | st.sampled_from(["1/3", "0", "-1", "1e400", "inf", "p", ""]))
json_values = st.recursive(scalars, lambda inner: st.lists(inner, max_size=4)
                           | st.dictionaries(st.text(max_size=8), inner, max_size=4), max_leaves=20)


def _paths(doc) -> list[tuple]:
    """Every key path of a JSON-like document (iteratively)."""
    out, stack = [], [((), doc)]
    while stack:
        path, value = stack.pop()
        out.append(path)
        if isinstance(value, dict):
            stack.extend((path + (k,), v) for k, v in value.items())
        elif isinstance(value, list):
            stack.extend((path + (k,), v) for k, v in enumerate(value))
    return sorted(out, key=repr)


@st.composite
def mutated(draw, base):
    """`base` with one random change: a subtree replaced, a key or item removed, or a key added."""
    doc = copy.deepcopy(base)
    path = draw(st.sampled_from(_paths(doc)))
    if not path:
        return draw(json_values)
    parent = doc
    for key in path[:-1]:
        parent = parent[key]
    action = draw(st.sampled_from(["replace", "remove", "add"]))
    if action == "replace":
        parent[path[-1]] = draw(json_values)
    elif action == "remove":
        del parent[path[-1]]
    elif isinstance(parent, dict):
        parent[draw(st.text(max_size=6))] = draw(json_values)
    else:
        parent.append(draw(json_values))
    return doc


def loaded_or_mitlkit_error(load, doc):
    try:
        return load(doc)
    except MitlkitError:
        return None


WORD = json.loads((EXAMPLES / "word_r1.json").read_text())
WTS_DOC = json.loads((EXAMPLES / "wts_example.json").read_text())
SCENARIO = tomllib.loads((EXAMPLES / "tiny.toml").read_text())


@pytest.fixture(scope="module")
def tiny_plan():
    from mitlkit import plan

    scenario = load_scenario(EXAMPLES / "tiny.toml")
    return scenario, json.loads(json.dumps(plan(scenario).to_json()))


def test_the_valid_documents_load():
    assert LassoWord.from_json(WORD) and WTS.from_json(WTS_DOC) and scenario_from_dict(SCENARIO)


@FUZZ
@given(st.one_of(json_values, mutated(WORD)))
def test_word_loader(doc):
    word = loaded_or_mitlkit_error(LassoWord.from_json, doc)
    assert word is None or isinstance(word, LassoWord)


@FUZZ
@given(st.one_of(json_values, mutated(WTS_DOC)))
def test_wts_loader(doc):
    wts = loaded_or_mitlkit_error(WTS.from_json, doc)
    assert wts is None or isinstance(wts, WTS)


@FUZZ
@given(st.one_of(json_values, mutated(SCENARIO)))
def test_scenario_loader(doc):
    scenario = loaded_or_mitlkit_error(scenario_from_dict, doc)
    assert scenario is None or scenario.agents


@FUZZ
@given(data=st.data())
def test_plan_loader(tiny_plan, data):
    scenario, base = tiny_plan
    doc = data.draw(st.one_of(json_values, mutated(base)))
    plan = loaded_or_mitlkit_error(lambda d: read_plan(d, "plan.json", scenario=scenario), doc)
    assert plan is None or isinstance(plan, Plan)


json_ish = st.text(alphabet='[]{}",:0123456789.eE+-truefalsnNIiy \n\\', max_size=60)
toml_ish = st.text(alphabet='[]{}"=,.0123456789eE+-_truefalsnaiabc \n#\'', max_size=60)


@FUZZ
@given(st.one_of(json_ish, st.text(max_size=40)))
def test_json_reader(text):
    loaded_or_mitlkit_error(lambda t: loads_json(t, "f.json"), text)


@FUZZ
@given(st.one_of(toml_ish, st.text(max_size=40)))
def test_toml_reader(text):
    loaded_or_mitlkit_error(lambda t: loads_toml(t, "f.toml"), text)


@FUZZ
@given(st.binary(max_size=80), st.sampled_from([".json", ".toml"]))
def test_file_reader_on_arbitrary_bytes(raw, suffix):
    with tempfile.TemporaryDirectory() as tmp:
        p = Path(tmp) / f"data{suffix}"
        p.write_bytes(raw)
        loaded_or_mitlkit_error(read_data, p)
