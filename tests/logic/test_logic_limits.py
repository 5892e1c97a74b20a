"""Formula values (validation, interning, cached hash/size/depth) and the limits on big formulas.

Deep and long formulas (issue 14 item 1) parse, print, normalize, evaluate, hash, pickle and
serialize without recursion; past `mitlkit.logic.limits` they are refused with an error naming the
limit. Exact exponents in constants (item 7).
"""
from __future__ import annotations

import copy
import json
import pickle
import threading
from fractions import Fraction

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import mitlkit.logic.ast as ast_module
from mitlkit.cli import main
from mitlkit.errors import FormulaError, InputError, MitlkitError, MitlSyntaxError
from mitlkit.logic.ast import (
    FALSE, TRUE, Always, And, Atom, Const, Eventually, Formula, Iff, Interval, Next, Not, Or, Release,
    Temporal, Until,
)
from mitlkit.logic.limits import (
    MAX_CONSTANT_DIGITS, MAX_FORMULA_DEPTH, MAX_FORMULA_LENGTH, MAX_FORMULA_SIZE, MAX_MAGNITUDE, MAX_TIME_SCALE,
    check_limits,
)
from mitlkit.logic.normal import simplify, to_nnf
from tests.support.automata import temporal_depth
from mitlkit.logic.numbers import fraction_text, fraction_to_json, rational_from_text
from mitlkit.logic.parser import parse
from mitlkit.logic.semantics import evaluate, truth_vector
from mitlkit.logic.serialize import formula_from_json, formula_to_json, json_text
from mitlkit.logic.words import LassoWord, to_fraction

p, q = Atom("p"), Atom("q")
#: p holds at positions 0, 1 (and every third position after), q at 1
WORD = LassoWord.periodic([(0, ["p"])], [(1, ["p", "q"]), (2, []), (5 / 2, ["q"])], 2)


def _not_chain(n: int, f: Formula = p) -> Formula:
    for _ in range(n):
        f = Not(f)
    return f


# -- construction --------------------------------------------------------------------------------

@pytest.mark.parametrize("build", [
    lambda: Not("p"),
    lambda: And(1, None),
    lambda: Until(p, q, interval="[0,1]"),
    lambda: Until(p, q, Interval(), Interval()),
    lambda: Until(p),
    lambda: Eventually(p, width=3),
    lambda: Next(p, arg=q),
    lambda: Atom("F"),
    lambda: Atom("true"),
    lambda: Atom(""),
    lambda: Atom("a b"),
    lambda: Atom(3),
    lambda: Const(1),
    lambda: Formula(),
    lambda: Temporal(p),
    lambda: Interval("1"),
    lambda: Interval(True),
    lambda: Interval(0, 1, lo_closed=1),
    lambda: Interval(0, float("inf")),
    lambda: Interval(2, 1),
    lambda: Interval(-1, None),
    lambda: Interval(0, None, True, True),
])
def test_wrong_parts_fail_on_construction(build):
    with pytest.raises(FormulaError) as info:
        build()
    assert isinstance(info.value, MitlkitError) and str(info.value)


def test_constructors_take_positional_and_keyword_arguments():
    i = Interval(0, 1, True, True)
    assert Until(p, q, i) is Until(p, q, interval=i) is Until(left=p, right=q, interval=i)
    assert Next(arg=p) is Next(p) is Next(p, Interval())
    assert Eventually(p, i).interval == i and Eventually(p).interval.is_default
    assert (Until(p, q).left, Until(p, q).right, Not(p).arg, And(p, q).right) == (p, q, p, q)
    assert Interval(0.5, 2).lo == Fraction(1, 2) and Interval(Fraction(1, 10), 0.3).hi == Fraction(3, 10)
    match Release(p, q, i):
        case Release(a, b, interval):
            assert (a, b, interval) == (p, q, i)


def test_formulas_are_immutable_interned_values():
    f = parse("G[0,5] (p -> F[1,2] q)")
    assert f is parse("G[0,5](p->F[1,2]q)") and hash(f) == hash(parse(str(f)))
    assert And(p, q) is not And(q, p) and And(p, q) != Or(p, q)
    assert {And(p, q): 1}[And(Atom("p"), Atom("q"))] == 1
    with pytest.raises(AttributeError):
        f.arg = p
    with pytest.raises(AttributeError):
        del f.arg
    assert copy.copy(f) is f and copy.deepcopy(f) is f
    assert pickle.loads(pickle.dumps(f)) is f
    assert eval(repr(f), vars(ast_module)) is f  # repr is the constructor call
    assert (f.size, f.depth, temporal_depth(f)) == (5, 3, 2)


def test_construction_from_threads_keeps_one_node_per_formula():
    out = []

    def build():
        out.append([Until(Atom(f"t{k}"), Next(Atom("t")), Interval(k, k + 1)) for k in range(300)])

    threads = [threading.Thread(target=build) for _ in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert all(a is b for row in out[1:] for a, b in zip(out[0], row))


def test_hash_and_equality_are_structural():
    big = parse(" && ".join(f"F[{k},{k + 1}] (p{k} U q{k})" for k in range(240)))
    assert big.size == 1199
    rebuilt = formula_from_json(json.loads(json.dumps(formula_to_json(big))))
    assert rebuilt is big and hash(rebuilt) == hash(big)


# -- deep and long formulas ----------------------------------------------------------------------

def test_600_nested_parentheses():
    assert parse("(" * 600 + "p" + ")" * 600) is p
    assert parse("(" * 600 + "p && q" + ")" * 600) is And(p, q)


@pytest.mark.slow
def test_chain_of_10000_and_parses_prints_normalizes_and_evaluates():
    f = parse(" && ".join(["p"] * 10_001))
    assert (f.size, f.depth) == (20_001, 10_000)
    assert parse(str(f)) is f and str(f).count("&&") == 10_000
    assert to_nnf(f) is f and simplify(f) is p  # p && p merges
    assert truth_vector(f, WORD) == truth_vector(p, WORD)
    negated = to_nnf(f, negate=True)
    assert negated.depth == 10_001 and truth_vector(negated, WORD) == tuple(not v for v in truth_vector(p, WORD))
    assert formula_from_json(formula_to_json(f)) is f
    text = json_text(formula_to_json(f))  # json.dumps would recurse 10,000 levels deep
    assert text.startswith('{"op": "and", "args": [{"op": "and", "args": [{') and text.endswith('"p"]}, "p"]}')
    assert text.count('{"op": "and", "args": [') == 10_000
    assert pickle.loads(pickle.dumps(f)) is f and repr(f).count("And(") == 10_000


@pytest.mark.slow
def test_until_chain_and_nested_next():
    u = parse(" U ".join(["p"] * 5_000))
    assert u.depth == 4_999 and parse(str(u)) is u
    assert evaluate(u, WORD) is evaluate(Until(p, p), WORD) is True
    x = parse("X[0,1] " * 3_000 + "p")
    assert x.depth == 3_000 and parse(str(x)) is x
    # X[0,1] from position 0: 1 - 0 = 1 is in [0,1], from 1 to 2 also, from 2 to 5/2: 1/2; p at 3 = false ...
    expected = all(WORD.time(i + 1) - WORD.time(i) <= 1 for i in range(3_000)) and "p" in WORD.letter(3_000)
    assert evaluate(x, WORD) is expected
    assert evaluate(to_nnf(Not(x)), WORD) is (not expected)


@pytest.mark.parametrize("text, limit", [
    ("!" * 100_000 + "p", "MAX_FORMULA_DEPTH"),
    ("F " * 20_000 + "p", "MAX_FORMULA_DEPTH"),
    (" || ".join(["(p && q)"] * 12_501), "MAX_FORMULA_SIZE"),
    ("p" + " " * MAX_FORMULA_LENGTH, "MAX_FORMULA_LENGTH"),
])
def test_formulas_past_a_limit_are_refused_naming_it(text, limit):
    with pytest.raises(MitlSyntaxError) as info:
        parse(text)
    assert limit in info.value.message and info.value.line == 1


def test_limits_are_exact():
    assert parse("!" * MAX_FORMULA_DEPTH + "p").depth == MAX_FORMULA_DEPTH
    with pytest.raises(MitlSyntaxError) as info:
        parse("!" * (MAX_FORMULA_DEPTH + 1) + "p")
    assert info.value.column == 1  # the outermost `!` is the one past the limit
    assert parse("p" + " " * (MAX_FORMULA_LENGTH - 1)) is p
    shallow = " || ".join(["(p && q)"] * 12_500)  # 50,000 - 1 nodes
    assert parse(shallow).size == MAX_FORMULA_SIZE - 1


def test_a_deep_formula_on_the_command_line_exits_2_with_one_message(capsys):
    assert main(["parse", "F " * 20_000 + "p"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("mitlkit: error: formula, column ") and "MAX_FORMULA_DEPTH = 15,000" in err
    assert "Traceback" not in err


def test_check_limits_for_formulas_built_in_python():
    deep = _not_chain(MAX_FORMULA_DEPTH)
    assert check_limits(deep) is deep
    with pytest.raises(InputError) as info:
        check_limits(Not(deep), where="scenario.toml: agents[0].formula")
    assert info.value.where == "scenario.toml: agents[0].formula" and "MAX_FORMULA_DEPTH" in info.value.message
    wide = p
    for _ in range(MAX_FORMULA_SIZE // 2):
        wide = Or(And(p, q), wide) if wide.depth < 100 else Or(wide, And(q, p))
    with pytest.raises(InputError, match="MAX_FORMULA_SIZE"):
        check_limits(Or(wide, wide))
    with pytest.raises(InputError, match="MAX_MAGNITUDE"):
        check_limits(Eventually(p, Interval(0, 10 ** MAX_CONSTANT_DIGITS)))
    with pytest.raises(InputError, match="MAX_MAGNITUDE"):
        check_limits(Eventually(p, Interval(0, MAX_MAGNITUDE + 1)))
    with pytest.raises(InputError, match="MAX_TIME_SCALE"):
        check_limits(Eventually(p, Interval(0, Fraction(1, MAX_TIME_SCALE + 1))))
    with pytest.raises(InputError, match=r"common denominator is about 10\^11"):  # 999983 and 999979 are primes
        check_limits(And(Eventually(p, Interval(0, Fraction(1, 999983))), Eventually(q, Interval(0, Fraction(1, 999979)))))
    assert check_limits(Eventually(p, Interval(Fraction(-0), MAX_MAGNITUDE))).depth == 1
    assert check_limits(Eventually(p, Interval(0, Fraction(1, MAX_TIME_SCALE)))).depth == 1


def test_nnf_of_nested_iff_shares_subformulas_and_its_tree_is_past_the_limit():
    f = p
    for k in range(40):
        f = Iff(Atom(f"a{k}"), f)
    nnf = to_nnf(f)
    assert len(list(nnf.subformulas())) < 40 * 8
    assert nnf.size > 2 ** 40
    with pytest.raises(InputError, match="MAX_FORMULA_SIZE"):
        check_limits(nnf, "negation normal form")


@pytest.mark.slow
def test_dropping_a_very_deep_formula_is_safe():
    f = _not_chain(50_000, Atom("drop_me"))
    assert f.depth == 50_000 and pickle.loads(pickle.dumps(f)) is f
    del f  # deallocating the chain must not overflow the C stack


def test_deep_json_round_trip_and_errors_name_the_node():
    f = Eventually(_not_chain(MAX_FORMULA_DEPTH - 1), Interval(0, 1))
    tree = formula_to_json(f)
    assert formula_from_json(tree) is f
    node = tree
    for _ in range(MAX_FORMULA_DEPTH - 100):
        node = node["args"][0]
    node["args"][0] = {"op": "next", "args": ["p"], "interval": {"lo": "x"}}
    with pytest.raises(InputError) as info:
        formula_from_json(tree)
    assert info.value.where == "formula" + ".args[0]" * (MAX_FORMULA_DEPTH - 99) + ".interval.lo"
    too_deep = "p"
    for _ in range(MAX_FORMULA_DEPTH + 1):
        too_deep = {"op": "not", "args": [too_deep]}
    with pytest.raises(InputError, match="MAX_FORMULA_DEPTH"):
        formula_from_json(too_deep)


@pytest.mark.parametrize("tree, where", [
    ({"op": "and", "args": ["p"]}, "formula.args"),
    ({"op": "not", "args": ["F"]}, "formula.args[0]"),
    ({"op": "not", "args": [3]}, "formula.args[0]"),
    ({"op": "nope"}, "formula"),
    ({"op": ["not"], "args": ["p"]}, "formula"),
    ([1, 2], "formula"),
    ({"op": "not", "args": ["p"], "interval": {"lo": 0}}, "formula.interval"),
    ({"op": "eventually", "args": ["p"], "interval": {"lo": 2, "hi": 1}}, "formula.args[0].interval"),
    ({"op": "eventually", "args": ["p"], "interval": {"lo": 0, "lo_closed": "yes"}}, "formula.interval.lo_closed"),
])
def test_json_errors(tree, where):
    wrapped = {"op": "not", "args": [tree]} if where.startswith("formula.args[0].") else tree
    with pytest.raises(InputError) as info:
        formula_from_json(wrapped)
    assert info.value.where == where


json_values = st.recursive(
    st.none() | st.booleans() | st.integers() | st.text(max_size=5) | st.floats(allow_nan=False),
    lambda inner: st.lists(inner, max_size=3) | st.dictionaries(st.text(max_size=3), inner, max_size=3),
    max_leaves=12,
)


@settings(max_examples=200, deadline=None)
@given(json_values, st.sampled_from([None, 0, 2]))
def test_json_text_is_json_dumps(value, indent):
    assert json_text(value, indent) == json.dumps(value, indent=indent)


# -- numbers ----------------------------------------------------------------------------------------

@pytest.mark.parametrize("text, value", [
    ("3", Fraction(3)), ("0.25", Fraction(1, 4)), ("1e308", Fraction(10) ** 308), ("2.5E-3", Fraction(1, 400)),
    (".5", Fraction(1, 2)), ("1.", Fraction(1)), ("4/6", Fraction(2, 3)), ("0e999999", Fraction(0)),
    ("1" + "0" * 999, Fraction(10) ** 999), ("1.5e+2", Fraction(150)), ("0000.100000", Fraction(1, 10)),
])
def test_rational_from_text_is_exact(text, value):
    assert rational_from_text(text) == value


@pytest.mark.parametrize("text, reason", [
    ("1e1000", "MAX_CONSTANT_DIGITS"), ("1e-1000", "MAX_CONSTANT_DIGITS"), ("9" * 1001, "MAX_CONSTANT_DIGITS"),
    ("1e99999999999999999999", "MAX_CONSTANT_DIGITS"), ("1/" + "3" * 1001, "MAX_CONSTANT_DIGITS"),
    ("1/0", "zero denominator"), ("e3", "not a number"), ("", "not a number"), ("-1", "sign"),
])
def test_rational_from_text_refuses(text, reason):
    with pytest.raises(ValueError, match=reason):
        rational_from_text(text)


def test_one_fraction_writer():
    assert [fraction_text(x) for x in (Fraction(3), Fraction(-1, 3), 7)] == ["3", "-1/3", "7"]
    assert [fraction_to_json(x) for x in (Fraction(3), Fraction(1, 3))] == [3, "1/3"]
    assert to_fraction("-1.5e1", "t") == -15 and to_fraction(" 1/3 ", "t") == Fraction(1, 3)
    with pytest.raises(InputError, match="MAX_CONSTANT_DIGITS"):
        to_fraction("1e999999999", "word.shift")


def test_exponents_in_intervals_are_exact():
    f = parse("F[0,1e12] p")
    assert f.interval.hi == 10 ** 12 and parse(str(f)) is f
    assert parse("G(2.5e-1, 1E1] q").interval == Interval(Fraction(1, 4), 10, False, True)
    assert parse("F[1e-6,2e-6] p").interval == Interval(Fraction(1, 10**6), Fraction(2, 10**6), True, True)
    with pytest.raises(MitlSyntaxError) as info:
        parse("F[0,1e1000] p")
    assert info.value.column == 5 and "MAX_CONSTANT_DIGITS" in info.value.message
    with pytest.raises(MitlSyntaxError) as info:
        parse("F[0," + "7" * 5000 + "] p")
    assert info.value.column == 5 and "digits" in info.value.message


@pytest.mark.parametrize("text, column, says", [
    ("F[1e999,2e999] p", 3, "1e999 is too large: numbers of magnitude at most 10^12 (MAX_MAGNITUDE)"),
    ("F[0,1000000000001] p", 5, "MAX_MAGNITUDE"),
    ("G[0,1.0000000000001e12] p", 5, "MAX_MAGNITUDE"),
    ("F[0,1e-300] green", 5, "1e-300 needs about 10^300 clock ticks per time unit (its denominator)"),
    ("F[0,1e-7] p", 5, "10,000,000 clock ticks"),
    ("p U(1/1000001,2] q", 5, "1/1000001 needs 1,000,001 clock ticks"),
    ("F[0,1/999983] p && G[0,1/999979] q", 24, "common denominator reaches about 10^11 clock ticks"),
    ("F[0,1/1000] p ||\n X[0,1/999983) q", 6, "common denominator"),
])
def test_interval_ends_past_the_bounds_are_refused_at_their_column(text, column, says):
    with pytest.raises(MitlSyntaxError) as info:
        parse(text)
    assert (info.value.line, info.value.column) == (text.count("\n") + 1, column)
    assert says in info.value.message and "MAX_" in info.value.message


def test_evaluate_refuses_a_bad_position():
    with pytest.raises(InputError):
        evaluate(p, WORD, -1)
    with pytest.raises(InputError):
        evaluate(p, WORD, 1.5)
    assert evaluate(TRUE, WORD, 7) and not evaluate(FALSE, WORD) and evaluate(Always(TRUE), WORD)


def test_the_compiler_refuses_a_formula_past_the_limits():
    from mitlkit.automata.compile import compile_tba

    with pytest.raises(InputError, match="MAX_FORMULA_DEPTH"):
        compile_tba(_not_chain(MAX_FORMULA_DEPTH + 1))
    with pytest.raises(MitlSyntaxError, match="MAX_FORMULA_DEPTH"):
        compile_tba("F " * (MAX_FORMULA_DEPTH + 1) + "p")


json_trees = st.recursive(
    st.none() | st.booleans() | st.integers() | st.sampled_from(["p", "q", "F", "", "x.1"]),
    lambda inner: st.lists(inner, max_size=3)
    | st.fixed_dictionaries({"op": st.sampled_from(["not", "and", "until", "next", "eventually", "x", 3])},
                            optional={"args": st.lists(inner, max_size=3) | inner,
                                      "interval": st.fixed_dictionaries({}, optional={
                                          "lo": st.integers(-1, 3) | st.sampled_from(["1/2", "1e999", "x", None]),
                                          "hi": st.integers(0, 4) | st.none(),
                                          "lo_closed": st.booleans() | st.none(),
                                          "hi_closed": st.booleans()}) | inner,
                                      "extra": inner}),
    max_leaves=10,
)


@settings(max_examples=300, deadline=None)
@given(json_trees)
def test_fuzz_formula_from_json(tree):
    try:
        f = formula_from_json(tree)
    except InputError:
        return
    assert formula_from_json(formula_to_json(f)) is f
