"""The size limits of formulas: what `parse` accepts and what the compiler may be given.

Every pass over formulas in `mitlkit.logic` is iterative, so these limits are not about Python's
recursion limit: they bound the time and memory a formula can cost before any real work starts.
They are checked while parsing (`parse` stops at the first node past a limit, with the column of
its operator) and by `check_limits` for formulas built in Python, e.g. at the compiler's entry.

- `MAX_FORMULA_LENGTH` = 200,000 characters of formula text (checked before parsing: even a text
  of only prefix operators or parentheses that long parses in a few seconds);
- `MAX_FORMULA_SIZE` = 50,000 nodes of the syntax tree (propositions, constants and operators,
  as written: a chain of 10,000 `&&` has 20,001);
- `MAX_FORMULA_DEPTH` = 15,000 nested operators on a root-to-leaf path (parentheses do not count:
  `p && q && ... ` with 10,000 `&&` has depth 10,000, `F F F p` has depth 3);
- `MAX_CONSTANT_DIGITS` = 1,000 digits for an interval end as written, `MAX_MAGNITUDE` = 10^12 for
  its value and `MAX_TIME_SCALE` = 10^6 for its denominator and for the common denominator of all
  of a formula's interval ends (`mitlkit.logic.numbers`).
"""
from __future__ import annotations

from ..errors import InputError
from .ast import Formula
from .numbers import MAX_CONSTANT_DIGITS, MAX_MAGNITUDE, MAX_TIME_SCALE, check_bounds, count_text, fraction_text

__all__ = ["MAX_CONSTANT_DIGITS", "MAX_MAGNITUDE", "MAX_TIME_SCALE", "MAX_FORMULA_DEPTH", "MAX_FORMULA_LENGTH", "MAX_FORMULA_SIZE",
           "check_limits", "depth_error", "size_error"]

MAX_FORMULA_LENGTH = 200_000
MAX_FORMULA_SIZE = 50_000
MAX_FORMULA_DEPTH = 15_000


def size_error(size: int) -> str:
    return (f"formula too large: {size:,} propositions and operators, more than the limit "
            f"MAX_FORMULA_SIZE = {MAX_FORMULA_SIZE:,}")


def depth_error(depth: int) -> str:
    return (f"formula nested too deeply: {depth:,} operators inside each other, more than the limit "
            f"MAX_FORMULA_DEPTH = {MAX_FORMULA_DEPTH:,}")


def check_limits(formula: Formula, where: str = "formula") -> Formula:
    """`formula` itself if it is within `MAX_FORMULA_SIZE`, `MAX_FORMULA_DEPTH`, and its interval ends
    within `MAX_MAGNITUDE` and `MAX_TIME_SCALE` (each, and their common denominator).

    Size and depth are cached on every node, so this is O(1) for them and one pass over the
    distinct intervals for the constants. Call it where formulas enter from Python rather than
    from `parse` (which checks as it goes).

    Raises
    ------
    InputError
        At `where`, naming the limit that is exceeded.

    Examples
    --------
    >>> from mitlkit.logic.ast import Atom, Not
    >>> check_limits(Not(Atom("p"))) == Not(Atom("p"))
    True
    """
    if formula.size > MAX_FORMULA_SIZE:
        raise InputError(where, size_error(formula.size))
    if formula.depth > MAX_FORMULA_DEPTH:
        raise InputError(where, depth_error(formula.depth))
    for c in set(formula.constants()):
        try:
            text = fraction_text(c)
            check_bounds(c, f"the interval end {text}" if len(text) <= 40 else "an interval end")
        except ValueError as e:
            raise InputError(where, str(e)) from None
    scale = formula.denominator_lcm()
    if scale > MAX_TIME_SCALE:
        raise InputError(where, f"the interval ends' common denominator is {count_text(scale)} clock ticks per "
                                "time unit; at most 10^6 (MAX_TIME_SCALE) are supported")
    return formula
