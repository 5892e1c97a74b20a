"""Print formulas back as text that parses to the same formula, with minimal parentheses.

The printer walks the syntax tree with an explicit stack and joins the pieces once, so it takes
time linear in the length of the text whatever the formula's depth.
"""
from __future__ import annotations

from typing import Union

from .ast import (
    Always, And, Atom, Binary, Const, Eventually, Formula, Iff, Implies, Next, Not, Or, Release, Until,
)

# Binding strength, loosest first, as in grammars/mitl.lark.
_PREC = {Iff: 1, Implies: 2, Or: 3, And: 4, Until: 5, Release: 5}
_UNARY = 6
_ATOMIC = 7
_RIGHT_ASSOC = {Implies, Until, Release}
_SYMBOL = {Iff: "<->", Implies: "->", Or: "||", And: "&&", Until: "U", Release: "R"}
_UNARY_SYMBOL = {Not: "!", Next: "X", Eventually: "F", Always: "G"}


def _prec(f: Formula) -> int:
    if isinstance(f, (Atom, Const)):
        return _ATOMIC
    if type(f) in _UNARY_SYMBOL:
        return _UNARY
    return _PREC[type(f)]


def _operand(f: Formula, needs_parentheses: bool) -> list[Union[Formula, str]]:
    return ["(", f, ")"] if needs_parentheses else [f]


def _pieces(f: Formula) -> list[Union[Formula, str]]:
    """`f`'s text one level down: strings, and the operands still to print."""
    if isinstance(f, Const):
        return ["true" if f.value else "false"]
    if isinstance(f, Atom):
        return [f.name]
    if isinstance(f, Not):
        return ["!", *_operand(f.arg, _prec(f.arg) < _UNARY)]
    if isinstance(f, (Next, Eventually, Always)):
        iv = "" if f.interval.is_default else str(f.interval)
        return [f"{_UNARY_SYMBOL[type(f)]}{iv} ", *_operand(f.arg, _prec(f.arg) < _UNARY)]
    cls = type(f)
    p = _PREC[cls]
    if isinstance(f, (Until, Release)):
        # U/R operands: the left is a unary, the right may be another U/R.
        iv = "" if f.interval.is_default else str(f.interval)
        return [*_operand(f.left, _prec(f.left) <= p), f" {_SYMBOL[cls]}{iv} ",
                *_operand(f.right, _prec(f.right) < p)]
    assert isinstance(f, Binary)  # And, Or, Implies, Iff: the formulas left
    right_assoc = cls in _RIGHT_ASSOC
    pl, pr = _prec(f.left), _prec(f.right)
    return [*_operand(f.left, pl < p or (pl == p and right_assoc)), f" {_SYMBOL[cls]} ",
            *_operand(f.right, pr < p or (pr == p and not right_assoc))]


def to_text(f: Formula) -> str:
    """The formula in the grammar's ASCII syntax; `parse(to_text(f)) == f`.

    Examples
    --------
    >>> from mitlkit.logic.ast import Atom, Interval
    >>> to_text(And(Or(Atom("p"), Atom("q")), Eventually(Atom("r"), Interval(1, 2, True, True))))
    '(p || q) && F[1,2] r'
    """
    out: list[str] = []
    stack: list[Union[Formula, str]] = [f]
    while stack:
        item = stack.pop()
        if isinstance(item, str):
            out.append(item)
        else:
            stack.extend(reversed(_pieces(item)))
    return "".join(out)
