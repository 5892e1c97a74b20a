"""Parse MITL text into a `Formula` with the one lark grammar (`grammars/mitl.lark`).

Every failure is a `MitlSyntaxError` with line, column, caret and what was expected; a raw lark
exception never escapes.
"""
from __future__ import annotations

from fractions import Fraction
from functools import lru_cache
from importlib import resources

from lark import Lark, Token, Transformer, UnexpectedCharacters, UnexpectedEOF, UnexpectedInput, UnexpectedToken

from ..errors import ArgumentTypeError, MitlSyntaxError
from .ast import (
    FALSE,
    TRUE,
    Always,
    And,
    Atom,
    Eventually,
    Formula,
    Iff,
    Implies,
    Interval,
    Next,
    Not,
    Or,
    Release,
    Until,
)

_TERMINAL_NAMES = {
    "LSQB": '"["', "RSQB": '"]"', "LPAR": '"("', "RPAR": '")"', "COMMA": '","',
    "CONST": "a number", "NAME": "an atomic proposition", "INF": '"inf"',
    "IFF": '"<->"', "IMP": '"->"', "OR": '"||"', "AND": '"&&"', "NOT": '"!"',
    "NEXT": '"X"', "EVENTUALLY": '"F"', "ALWAYS": '"G"', "UNTIL": '"U"', "RELEASE": '"R"',
    "TRUE": '"true"', "FALSE": '"false"', "$END": "end of input",
}


def grammar_text() -> str:
    """The grammar, read from the installed package (`mitlkit.grammars`)."""
    return resources.files("mitlkit.grammars").joinpath("mitl.lark").read_text(encoding="utf-8")


@lru_cache(maxsize=1)
def _parser() -> Lark:
    return Lark(grammar_text(), parser="lalr", lexer="contextual", maybe_placeholders=False)


def _const(tok: Token, text: str) -> Fraction:
    try:
        return Fraction(str(tok))
    except ZeroDivisionError:
        raise MitlSyntaxError(f"zero denominator in {tok!s}", text, tok.line, tok.column) from None


class _Interval:
    """A parsed interval, wrapped so the transformer tells it apart from the tokens beside it."""

    def __init__(self, interval: Interval):
        self.interval = interval


class _ToAst(Transformer):
    def __init__(self, text: str):
        super().__init__()
        self.text = text

    def atom(self, c):
        return Atom(str(c[0]))

    def true(self, _c):
        return TRUE

    def false(self, _c):
        return FALSE

    def group(self, c):
        return c[1]

    def not_(self, c):
        return Not(c[1])

    def and_(self, c):
        return And(c[0], c[2])

    def or_(self, c):
        return Or(c[0], c[2])

    def implies(self, c):
        return Implies(c[0], c[2])

    def iff(self, c):
        return Iff(c[0], c[2])

    def upper(self, c):
        if c[0].type == "INF":
            return (None, False)
        return (_const(c[0], self.text), c[1].type == "RSQB")

    def interval(self, c):
        left, lo_tok, _comma, (hi, hi_closed) = c
        lo = _const(lo_tok, self.text)
        if hi is not None and not lo < hi:
            kind = "punctual" if lo == hi else "empty"
            raise MitlSyntaxError(
                f"{kind} interval: MITL needs lower < upper bound", self.text, left.line, left.column
            )
        return _Interval(Interval(lo, hi, left.type == "LSQB", hi_closed))

    @staticmethod
    def _split(c):
        if len(c) == 3:
            return c[1].interval, c[2]
        return Interval(), c[1]

    def next_(self, c):
        i, a = self._split(c)
        return Next(a, i)

    def eventually(self, c):
        i, a = self._split(c)
        return Eventually(a, i)

    def always(self, c):
        i, a = self._split(c)
        return Always(a, i)

    def _binary(self, cls, c):
        if len(c) == 4:
            return cls(c[0], c[3], c[2].interval)
        return cls(c[0], c[2], Interval())

    def until(self, c):
        return self._binary(Until, c)

    def release(self, c):
        return self._binary(Release, c)


def _expected(e: UnexpectedInput) -> tuple[str, ...]:
    names = getattr(e, "expected", None) or getattr(e, "allowed", None) or ()
    return tuple(sorted({_TERMINAL_NAMES.get(n, n) for n in names}))


def parse(text: str) -> Formula:
    """Parse MITL `text`; raise `MitlSyntaxError` pointing at the first problem."""
    if not isinstance(text, str):
        raise ArgumentTypeError("formula", f"parse() takes the formula as a string, got {type(text).__name__}")
    try:
        tree = _parser().parse(text)
    except UnexpectedToken as e:
        if e.token.type == "$END":
            line, col = _end_position(text)
            raise MitlSyntaxError("unexpected end of formula", text, line, col, _expected(e)) from None
        raise MitlSyntaxError(f"unexpected {e.token!s}", text, e.line, e.column, _expected(e)) from None
    except UnexpectedCharacters as e:
        ch = text[e.pos_in_stream] if e.pos_in_stream < len(text) else ""
        raise MitlSyntaxError(f"unexpected character {ch!r}", text, e.line, e.column, _expected(e)) from None
    except UnexpectedEOF as e:
        line, col = _end_position(text)
        raise MitlSyntaxError("unexpected end of formula", text, line, col, _expected(e)) from None
    try:
        return _ToAst(text).transform(tree)
    except Exception as e:  # lark wraps transformer errors in VisitError
        inner = getattr(e, "orig_exc", e)
        if isinstance(inner, MitlSyntaxError):
            raise inner from None
        raise


def _end_position(text: str) -> tuple[int, int]:
    lines = text.splitlines() or [""]
    if text.endswith("\n"):
        return len(lines) + 1, 1
    return len(lines), len(lines[-1]) + 1
