"""Grammar, precedence, printer round trip and syntax errors."""
from fractions import Fraction

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mitlkit.errors import InputError, MitlkitError, MitlSyntaxError
from mitlkit.logic.ast import (
    FALSE, TRUE, Always, And, Atom, Eventually, Formula, Iff, Implies, Interval, Next, Not, Or, Release, Until,
)
from mitlkit.logic.limits import MAX_FORMULA_DEPTH
from mitlkit.logic.parser import _cache_file, _parser, parse
from tests.support.strategies import formulas

p, q, r, s = Atom("p"), Atom("q"), Atom("r"), Atom("s")


@pytest.mark.parametrize(
    "text, expected",
    [
        ("p", p),
        ("true", TRUE),
        ("false", FALSE),
        ("!p", Not(p)),
        ("not p", Not(p)),
        ("¬p", Not(p)),
        ("p && q", And(p, q)),
        ("p & q", And(p, q)),
        ("p and q", And(p, q)),
        ("p ∧ q", And(p, q)),
        ("p || q", Or(p, q)),
        ("p | q", Or(p, q)),
        ("p or q", Or(p, q)),
        ("p ∨ q", Or(p, q)),
        ("p -> q", Implies(p, q)),
        ("p → q", Implies(p, q)),
        ("p <-> q", Iff(p, q)),
        ("X p", Next(p)),
        ("○ p", Next(p)),
        ("F p", Eventually(p)),
        ("◇ p", Eventually(p)),
        ("G p", Always(p)),
        ("□ p", Always(p)),
        ("p U q", Until(p, q)),
        ("p 𝒰 q", Until(p, q)),
        ("p R q", Release(p, q)),
        ("F[1,2] p", Eventually(p, Interval(1, 2, True, True))),
        ("F(1,2] p", Eventually(p, Interval(1, 2, False, True))),
        ("F[1,2) p", Eventually(p, Interval(1, 2, True, False))),
        ("F(1,2) p", Eventually(p, Interval(1, 2, False, False))),
        ("F[1,inf) p", Eventually(p, Interval(1, None, True, False))),
        ("F(1,∞) p", Eventually(p, Interval(1, None, False, False))),
        ("F[0.2,1.0] green", Eventually(Atom("green"), Interval(Fraction(1, 5), 1, True, True))),
        ("G[1/3,2/3) x_1.y", Always(Atom("x_1.y"), Interval(Fraction(1, 3), Fraction(2, 3), True, False))),
        ("p U[0,3] q", Until(p, q, Interval(0, 3, True, True))),
        ("X[0,1) q", Next(q, Interval(0, 1, True, False))),
        ("F[0,1e3] p", Eventually(p, Interval(0, 1000, True, True))),
        ("F[1.5E-1,2e+0) p", Eventually(p, Interval(Fraction(3, 20), 2, True, False))),
        ("F[.5,7.) p", Eventually(p, Interval(Fraction(1, 2), 7, True, False))),
    ],
)
def test_syntax(text, expected):
    assert parse(text) == expected


@pytest.mark.parametrize(
    "text, expected",
    [
        # unary binds tightest, then U/R, &&, ||, ->, <->
        ("!p && q", And(Not(p), q)),
        ("F p U q", Until(Eventually(p), q)),
        ("p U q && r", And(Until(p, q), r)),
        ("p && q || r", Or(And(p, q), r)),
        ("p || q && r", Or(p, And(q, r))),
        ("p || q -> r", Implies(Or(p, q), r)),
        ("p -> q <-> r", Iff(Implies(p, q), r)),
        # -> and U/R are right-associative; && || <-> left-associative
        ("p -> q -> r", Implies(p, Implies(q, r))),
        ("p U q U r", Until(p, Until(q, r))),
        ("p U q R r", Until(p, Release(q, r))),
        ("p && q && r", And(And(p, q), r)),
        ("p <-> q <-> r", Iff(Iff(p, q), r)),
        ("G (p -> F[1,2] q)", Always(Implies(p, Eventually(q, Interval(1, 2, True, True))))),
        ("F (1,2) p", Eventually(p, Interval(1, 2, False, False))),
        ("F (p)", Eventually(p)),
    ],
)
def test_precedence(text, expected):
    assert parse(text) == expected


def test_keywords_do_not_swallow_names():
    assert parse("Green && Fx || or1 || Xy") == Or(Or(And(Atom("Green"), Atom("Fx")), Atom("or1")), Atom("Xy"))
    assert parse("F Finf") == Eventually(Atom("Finf"))


def test_default_interval_is_printed_as_nothing():
    assert str(parse("F[0,inf) p")) == "F p"
    assert parse("F[0,inf) p") == parse("F p")


@pytest.mark.parametrize(
    "text, column, fragment",
    [
        ("F[2,1] p", 2, "empty interval"),
        ("F[2,2] p", 2, "punctual interval"),
        ("G (1,1] p", 3, "punctual interval"),
        ("F[1,2 p", 7, "expected"),
        ("p &&", 5, "end of formula"),
        ("p $ q", 3, "unexpected character"),
        ("", 1, "end of formula"),
        ("F[1,inf] p", 8, "unexpected"),
        ("(p", 3, "end of formula"),
        ("p q", 3, "unexpected"),
        ("F[0,1e1000] p", 5, "MAX_CONSTANT_DIGITS"),
        ("F[1/0,2] p", 3, "zero denominator"),
        ("F[0,1/3e2] p", 8, "unexpected"),
        ("F[0,1e] p", 6, "unexpected e"),
    ],
)
def test_syntax_errors_point_at_the_problem(text, column, fragment):
    with pytest.raises(MitlSyntaxError) as info:
        parse(text)
    e = info.value
    assert isinstance(e, MitlkitError)
    assert e.column == column and e.line == 1
    assert fragment in str(e)
    caret_line = str(e).splitlines()[-1]
    assert caret_line.index("^") - 2 == column - 1


def test_multiline_error_line_number():
    with pytest.raises(MitlSyntaxError) as info:
        parse("p &&\n  q ||\n  )")
    assert info.value.line == 3 and info.value.column == 3


@settings(max_examples=300, deadline=None)
@given(st.text(alphabet="pqFGXUR!&|-<>()[],.0123456789/ inf", max_size=30))
def test_random_strings_raise_only_syntax_errors(text):
    try:
        parse(text)
    except MitlSyntaxError:
        pass


@settings(max_examples=300, deadline=None)
@given(st.text(max_size=20))
def test_random_unicode_raises_only_syntax_errors(text):
    try:
        parse(text)
    except MitlSyntaxError:
        pass


@pytest.mark.slow
@settings(max_examples=500, deadline=None)
@given(formulas())
def test_print_parse_round_trip(f):
    assert parse(str(f)) == f


def test_non_text_is_an_input_error():
    with pytest.raises(InputError):
        parse(123)


def test_the_parser_tables_are_cached_in_the_users_cache_directory(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    try:
        written = []
        for _ in range(2):  # the first build writes the cache, the second reads it (and leaves it alone)
            _parser.cache_clear()
            assert parse("F[1,2] p") == Eventually(p, Interval(1, 2, True, True))
            assert _cache_file().startswith(str(tmp_path / "mitlkit"))
            (cache,) = (tmp_path / "mitlkit").iterdir()
            written.append((cache.name, cache.stat().st_mtime_ns))
        assert written[0] == written[1] and written[0][0] == _cache_file().rsplit("/", 1)[1]
        blocked = tmp_path / "file"
        blocked.write_text("")
        monkeypatch.setenv("XDG_CACHE_HOME", str(blocked))  # a file, not a directory: no cache, still parses
        _parser.cache_clear()
        assert _cache_file() is False and parse("G p") == Always(p)
    finally:
        _parser.cache_clear()


def test_the_parser_is_built_once():
    parse("p")
    parse("q U r")
    assert _parser.cache_info().currsize == 1 and _parser.cache_info().misses <= 1


# -- fuzz: any text gives a Formula or a MitlkitError, never another exception ------------------

def _parses_or_refuses(text: str) -> None:
    try:
        f = parse(text)
    except MitlkitError:
        return
    assert isinstance(f, Formula)
    assert parse(str(f)) is f


PIECES = ["p", "q", "x_1.y", "true", "false", " ", "\n", "(", ")", "[", "]", ",", "!", "~", "&&", "||", "->", "<->",
          "X", "F", "G", "U", "R", "inf", "∞", "◇", "1", "0", "2.5", "1e3", "e", "E-7", "/", ".", "+", "-", "9" * 60]


@settings(max_examples=400, deadline=None)
@given(st.lists(st.sampled_from(PIECES), max_size=30).map(" ".join))
def test_fuzz_token_soup(text):
    _parses_or_refuses(text)


@settings(max_examples=300, deadline=None)
@given(st.text(max_size=40))
def test_fuzz_any_unicode(text):
    _parses_or_refuses(text)


@pytest.mark.slow
@settings(max_examples=15, deadline=None)
@given(st.sampled_from(["(", "!", "F ", "G[1,2) ", "X[0,1] ", "p U ", "p && ", "q <-> ", "p -> "]),
       st.integers(0, 1_000) | st.sampled_from([MAX_FORMULA_DEPTH - 1, MAX_FORMULA_DEPTH, MAX_FORMULA_DEPTH + 1]),
       st.sampled_from(["p", "p)", "(p", ""]))
def test_fuzz_deep_nesting(prefix, n, core):
    closing = ")" * n if prefix == "(" else ""
    _parses_or_refuses(prefix * n + core + closing)


@settings(max_examples=60, deadline=None)
@given(st.text("0123456789", min_size=1, max_size=3000), st.sampled_from(["", "e", "e-", "E+", ".", "/"]),
       st.text("0123456789", max_size=2000))
def test_fuzz_huge_numbers(digits, joint, tail):
    _parses_or_refuses(f"F[0,{digits}{joint}{tail}] p")
    _parses_or_refuses(f"G({digits}{joint}{tail},inf) p")
