"""Parse MITL text into a `Formula` with the one lark grammar (`mitlkit/grammars/mitl.lark`).

Every failure is a `MitlSyntaxError` with line, column, caret and what was expected; a raw lark
exception never escapes. The LALR parser is built once per process, from lark's cache of the
analysed grammar (in the user's cache directory) when it is there, and builds formula nodes as it reduces (no parse tree, no
recursion), checking the limits of `mitlkit.logic.limits` at each node: the first node past
`MAX_FORMULA_SIZE` or `MAX_FORMULA_DEPTH` stops the parse with the column of its operator.
"""
from __future__ import annotations

import math
import os
import sys
from functools import lru_cache
from typing import cast
from importlib import resources

import lark
from lark import Lark, Token, Transformer, UnexpectedCharacters, UnexpectedEOF, UnexpectedInput, UnexpectedToken

from ..errors import InputError, MitlSyntaxError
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
from .limits import MAX_FORMULA_DEPTH, MAX_FORMULA_LENGTH, MAX_FORMULA_SIZE, depth_error, size_error
from .numbers import MAX_TIME_SCALE, check_bounds, count_text, rational_from_text

__all__ = ["atom_column", "constant_column", "grammar_text", "parse"]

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


class _Refused(Exception):
    """Raised by a reduction: `message` about the text at `token` (turned into a MitlSyntaxError)."""

    def __init__(self, message: str, token: Token):
        super().__init__(message)
        self.message = message
        self.token = token


def _checked(node: Formula, token: Token) -> Formula:
    if node.size > MAX_FORMULA_SIZE:
        raise _Refused(size_error(node.size), token)
    if node.depth > MAX_FORMULA_DEPTH:
        raise _Refused(depth_error(node.depth), token)
    return node


def _const(tok: Token):
    try:
        return check_bounds(rational_from_text(str(tok)), str(tok))
    except ValueError as e:
        raise _Refused(str(e), tok) from None


def _time_scale_error(text: str) -> _Refused:
    """The refusal of a formula whose interval ends' common denominator exceeds `MAX_TIME_SCALE`,
    at the first constant (in reading order) that takes it past the bound."""
    scale = 1
    for tok in _parser().lex(text):
        if tok.type == "CONST":
            scale = math.lcm(scale, rational_from_text(str(tok)).denominator)
            if scale > MAX_TIME_SCALE:
                return _Refused(f"the interval ends' common denominator reaches {count_text(scale)} clock ticks "
                                "per time unit here; at most 10^6 (MAX_TIME_SCALE) are supported", tok)
    raise AssertionError("the formula's constants were lexed from its text")  # pragma: no cover


class _Interval:
    """A parsed interval, wrapped so that the reductions tell it apart from the tokens beside it."""

    __slots__ = ("interval",)

    def __init__(self, interval: Interval):
        self.interval = interval


class _Build(Transformer):
    """The reductions of the grammar's rules: each builds one formula node (children are built)."""

    def atom(self, c):
        return Atom(str(c[0]))

    def true(self, _c):
        return TRUE

    def false(self, _c):
        return FALSE

    def group(self, c):
        return c[1]

    def not_(self, c):
        return _checked(Not(c[1]), c[0])

    def and_(self, c):
        return _checked(And(c[0], c[2]), c[1])

    def or_(self, c):
        return _checked(Or(c[0], c[2]), c[1])

    def implies(self, c):
        return _checked(Implies(c[0], c[2]), c[1])

    def iff(self, c):
        return _checked(Iff(c[0], c[2]), c[1])

    def upper(self, c):
        return (None, False) if c[0].type == "INF" else (c[0], c[1].type == "RSQB")

    def interval(self, c):
        left, lo_tok, _comma, (hi_tok, hi_closed) = c
        lo = _const(lo_tok)
        hi = None if hi_tok is None else _const(hi_tok)
        if hi is not None and not lo < hi:
            raise _Refused(f"{'punctual' if lo == hi else 'empty'} interval: MITL needs lower < upper bound", left)
        return _Interval(Interval(lo, hi, left.type == "LSQB", hi_closed))

    @staticmethod
    def _unary(cls, c):
        if len(c) == 3:
            return _checked(cls(c[2], c[1].interval), c[0])
        return _checked(cls(c[1]), c[0])

    def next_(self, c):
        return self._unary(Next, c)

    def eventually(self, c):
        return self._unary(Eventually, c)

    def always(self, c):
        return self._unary(Always, c)

    @staticmethod
    def _binary(cls, c):
        if len(c) == 4:
            return _checked(cls(c[0], c[3], c[2].interval), c[1])
        return _checked(cls(c[0], c[2]), c[1])

    def until(self, c):
        return self._binary(Until, c)

    def release(self, c):
        return self._binary(Release, c)


def _cache_file() -> str | bool:
    """Where lark keeps the analysed tables: a file in the user's own cache directory, or False.

    Not lark's `cache=True`, whose file in the shared temporary directory has a predictable name
    that another user could plant a pickle at. Lark checks the grammar's and its own digest in
    the file and rebuilds a stale one; a directory that cannot be made, or that belongs to
    someone else, means no cache (the tables are then analysed in every process, ~30 ms).
    """
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    folder = os.path.join(base, "mitlkit")
    try:
        os.makedirs(folder, mode=0o700, exist_ok=True)
        if hasattr(os, "getuid") and os.stat(folder).st_uid != os.getuid():
            return False
    except OSError:
        return False
    return os.path.join(folder, f"mitl-grammar-lark{lark.__version__}-py{sys.version_info[0]}.{sys.version_info[1]}.cache")


@lru_cache(maxsize=1)
def _parser() -> Lark:
    return Lark(grammar_text(), parser="lalr", lexer="contextual", maybe_placeholders=False,
                transformer=_Build(), cache=_cache_file())


def _expected(e: UnexpectedInput) -> tuple[str, ...]:
    names = getattr(e, "expected", None) or getattr(e, "allowed", None) or ()
    return tuple(sorted({_TERMINAL_NAMES.get(n, n) for n in names}))


def _position(text: str, index: int) -> tuple[int, int]:
    """1-based line and column of `text[index]`."""
    line = text.count("\n", 0, index) + 1
    return line, index - (text.rfind("\n", 0, index) + 1) + 1


def parse(text: str) -> Formula:
    """Parse MITL `text` into a `Formula`.

    Raises
    ------
    MitlSyntaxError
        Pointing at the first problem: a syntax error, a punctual or empty interval, a number
        past `MAX_CONSTANT_DIGITS`, `MAX_MAGNITUDE` or `MAX_TIME_SCALE` (its own denominator, or
        the common denominator of the interval ends up to it: `mitlkit.logic.numbers`), or a formula past `MAX_FORMULA_LENGTH`, `MAX_FORMULA_SIZE` or
        `MAX_FORMULA_DEPTH` (`mitlkit.logic.limits`), naming the limit.
    InputError
        When `text` is not a string.

    Examples
    --------
    >>> str(parse("G[0,5] (p -> F[1,2] q)"))
    'G[0,5] (p -> F[1,2] q)'
    """
    if not isinstance(text, str):
        raise InputError("formula", f"expected the formula as text (a str), got {type(text).__name__}")
    if len(text) > MAX_FORMULA_LENGTH:
        line, col = _position(text, MAX_FORMULA_LENGTH)
        raise MitlSyntaxError(f"formula too long: {len(text):,} characters, more than the limit "
                              f"MAX_FORMULA_LENGTH = {MAX_FORMULA_LENGTH:,}", text, line, col)
    try:
        formula = cast(Formula, _parser().parse(text))  # the transformer builds formula nodes
        if formula.denominator_lcm() > MAX_TIME_SCALE:
            raise _time_scale_error(text)
        return formula
    except _Refused as e:
        # lark types a token's position Optional; tokens of the lexer, as here, always carry it
        raise MitlSyntaxError(e.message, text, e.token.line or 1, e.token.column or 1) from None
    except UnexpectedToken as e:
        if e.token.type == "$END":
            line, col = _end_position(text)
            raise MitlSyntaxError("unexpected end of formula", text, line, col, _expected(e)) from None
        raise MitlSyntaxError(f"unexpected {e.token!s}", text, e.line, e.column, _expected(e)) from None
    except UnexpectedCharacters as e:
        pos = e.pos_in_stream if e.pos_in_stream is not None else len(text)
        ch = text[pos] if pos < len(text) else ""
        raise MitlSyntaxError(f"unexpected character {ch!r}", text, e.line, e.column, _expected(e)) from None
    except UnexpectedEOF as e:
        line, col = _end_position(text)
        raise MitlSyntaxError("unexpected end of formula", text, line, col, _expected(e)) from None


def atom_column(text: str, atom: str) -> tuple[int, int]:
    """1-based line and column of the first occurrence of proposition `atom` in the formula `text`.

    >>> atom_column("G F[0,4] (r1.dock && r3.dock)", "r3.dock")
    (1, 22)
    """
    for tok in _parser().lex(text):
        if tok.type == "NAME" and str(tok) == atom:
            return tok.line or 1, tok.column or 1
    return 1, 1


def constant_column(text: str, limit) -> tuple[int, int] | None:
    """1-based line and column of the first interval end in the formula `text` above `limit`
    (a number), or None if there is none.

    >>> constant_column("F[0,5] p && G[0,1e9] q", 1000)
    (1, 17)
    """
    for tok in _parser().lex(text):
        if tok.type == "CONST" and rational_from_text(str(tok)) > limit:
            return tok.line or 1, tok.column or 1
    return None


def _end_position(text: str) -> tuple[int, int]:
    lines = text.splitlines() or [""]
    if text.endswith("\n"):
        return len(lines) + 1, 1
    return len(lines), len(lines[-1]) + 1
