"""Exact rationals as text: the one reader (decimals, exponents, ratios) and the one writer.

Every interval end, timestamp and weight in mitlkit is a `Fraction`. `rational_from_text` reads
what a user writes (`3`, `0.25`, `1e308`, `2.5E-3`, `1/3`) exactly, refusing numbers whose
numerator or denominator would need more than `MAX_CONSTANT_DIGITS` decimal digits before it
builds them (so `1e999999999` is an error, not minutes of arithmetic). `check_bounds` refuses a
number a user wrote (interval end, time, weight, scenario parameter) of magnitude above
`MAX_MAGNITUDE` (10^12) or with a denominator above `MAX_TIME_SCALE` (10^6 clock ticks per time
unit): the engines scale times to integers by the common denominator, and these bounds keep every
scaled constant within 64 bits and every exploration's clock values small enough to enumerate.
`fraction_text` writes a rational back as `3` or `1/3`; `fraction_to_json` keeps integers as JSON
numbers.
"""
from __future__ import annotations

import re
from fractions import Fraction

__all__ = ["MAX_CONSTANT_DIGITS", "MAX_MAGNITUDE", "MAX_TIME_SCALE", "check_bounds", "count_text", "too_large_text", "fraction_text", "fraction_to_json", "rational_from_text", "within_constant_limit"]

#: Most significant digits a written constant may have, and most digits of its numerator and of its
#: denominator in lowest terms (`1e999` is fine, `1e1000` and `1e-1000` are not).
MAX_CONSTANT_DIGITS = 1000

#: Largest magnitude of a number a user writes (interval ends, times, weights, scenario parameters).
MAX_MAGNITUDE = 10**12
#: Most clock ticks per time unit: the largest denominator of such a number, and of the common
#: denominator by which an engine scales a formula's (and a WTS's, a scenario's dt) constants.
MAX_TIME_SCALE = 10**6

_DECIMAL = re.compile(r"([+-]?)([0-9]*)(?:\.([0-9]*))?(?:[eE]([+-]?)([0-9]+))?")
_RATIO = re.compile(r"([+-]?)([0-9]+)/([0-9]+)")
_LIMIT = 10 ** MAX_CONSTANT_DIGITS


def fraction_text(q: Fraction | int) -> str:
    """`q` as exact text: `3`, `-2`, `1/3` (what the grammar and the file readers accept back).

    Examples
    --------
    >>> fraction_text(Fraction(6, 4)), fraction_text(Fraction(3))
    ('3/2', '3')
    """
    q = Fraction(q)
    return str(q.numerator) if q.denominator == 1 else f"{q.numerator}/{q.denominator}"


def fraction_to_json(q: Fraction | int) -> int | str:
    """Integers as JSON numbers, other rationals as exact strings "p/q"."""
    q = Fraction(q)
    return q.numerator if q.denominator == 1 else f"{q.numerator}/{q.denominator}"


def _too_long() -> ValueError:
    return ValueError(f"number too large or too precise: at most {MAX_CONSTANT_DIGITS} digits "
                      f"(MAX_CONSTANT_DIGITS) in its numerator and denominator")


def rational_from_text(text: str, *, signed: bool = False) -> Fraction:
    """The exact rational written as `text`: an integer, a decimal with an optional exponent, or `p/q`.

    Decimals are read as written (`0.1` is 1/10, `1e308` is 10**308, exactly). A sign is
    accepted only when `signed`. Raises `ValueError` with a one-line reason (not a number, zero
    denominator, more than `MAX_CONSTANT_DIGITS` significant digits as written, or a numerator or
    denominator in lowest terms of more than `MAX_CONSTANT_DIGITS` digits); callers add where the
    text came from.

    Examples
    --------
    >>> rational_from_text("2.5e-1"), rational_from_text("4/6")
    (Fraction(1, 4), Fraction(2, 3))
    """
    m = _RATIO.fullmatch(text)
    if m is not None:
        sign, num, den = m.group(1), m.group(2).lstrip("0"), m.group(3).lstrip("0")
        if sign and not signed:
            raise ValueError("a sign is not allowed here")
        if not den:
            raise ValueError("zero denominator")
        if len(num) > MAX_CONSTANT_DIGITS or len(den) > MAX_CONSTANT_DIGITS:
            raise _too_long()
        return _checked(Fraction(int(num or "0"), int(den)), sign)
    m = _DECIMAL.fullmatch(text)
    if m is None or not (m.group(2) or m.group(3)):
        raise ValueError("not a number")
    sign, whole, frac, exp_sign, exp = m.group(1), m.group(2), (m.group(3) or "").rstrip("0"), m.group(4), m.group(5)
    if sign and not signed:
        raise ValueError("a sign is not allowed here")
    digits = (whole + frac).lstrip("0")
    if not digits:
        return Fraction(0)
    exp = (exp or "0").lstrip("0") or "0"
    if len(exp) > len(str(4 * MAX_CONSTANT_DIGITS)):
        raise _too_long()
    shift = (-int(exp) if exp_sign == "-" else int(exp)) - len(frac)  # value = digits * 10**shift
    if len(digits) > MAX_CONSTANT_DIGITS or abs(shift) > 2 * MAX_CONSTANT_DIGITS:
        raise _too_long()  # (with |shift| that large, the lowest terms are past the limit too)
    q = Fraction(int(digits) * 10 ** shift) if shift >= 0 else Fraction(int(digits), 10 ** -shift)
    return _checked(q, sign)


def _checked(q: Fraction, sign: str) -> Fraction:
    if not within_constant_limit(q):
        raise _too_long()
    return -q if sign == "-" else q


def within_constant_limit(q: Fraction) -> bool:
    """Whether `q`'s numerator and denominator (in lowest terms) have at most `MAX_CONSTANT_DIGITS` digits."""
    return abs(q.numerator) < _LIMIT and q.denominator < _LIMIT


def count_text(n: int) -> str:
    """`n` with thousands separators below a billion, else as its order of magnitude (`about 10^300`).

    Examples
    --------
    >>> count_text(1_000_001), count_text(10**300)
    ('1,000,001', 'about 10^300')
    """
    return f"{n:,}" if n < 10**9 else f"about 10^{len(str(n)) - 1}"


def too_large_text(shown: str) -> str:
    """The one reason given for a number past `MAX_MAGNITUDE` (formulas, WTS and word files, scenarios alike).

    >>> too_large_text("1e999")
    '1e999 is too large: numbers of magnitude at most 10^12 (MAX_MAGNITUDE) are supported'
    """
    return f"{shown} is too large: numbers of magnitude at most 10^12 (MAX_MAGNITUDE) are supported"


def check_bounds(q: Fraction, shown: str) -> Fraction:
    """`q` itself if its magnitude is at most `MAX_MAGNITUDE` and its denominator at most
    `MAX_TIME_SCALE`; else a `ValueError` with a one-line reason about `shown` (how it was written).

    Examples
    --------
    >>> check_bounds(Fraction(1, 4), "0.25")
    Fraction(1, 4)
    >>> check_bounds(Fraction(1, 10**300), "1e-300")
    Traceback (most recent call last):
    ...
    ValueError: 1e-300 needs about 10^300 clock ticks per time unit (its denominator); at most 10^6 (MAX_TIME_SCALE) are supported
    """
    if abs(q) > MAX_MAGNITUDE:
        raise ValueError(too_large_text(shown))
    if q.denominator > MAX_TIME_SCALE:
        raise ValueError(f"{shown} needs {count_text(q.denominator)} clock ticks per time unit (its denominator); "
                         "at most 10^6 (MAX_TIME_SCALE) are supported")
    return q
