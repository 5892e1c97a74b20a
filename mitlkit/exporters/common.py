"""Shared pieces of the exporters: integer scaling of rational constants and tool-safe identifiers.

UPPAAL and TChecker only know integer constants. Every exporter multiplies all rational constants
of what it writes (clock bounds, WTS weights) by one `Scale` — the LCM of their denominators — and
states the factor in the output, so `c <= 5/2` with scale 2 becomes `c <= 5` and 1 model time unit
is 2 tool time units. Names (locations, clocks, propositions, states of a product) become
identifiers `[A-Za-z_][A-Za-z0-9_]*` that avoid the tools' keywords and never collide.
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass
from fractions import Fraction
from typing import Iterable

from mitlkit.errors import ArgumentError, InputError
from mitlkit.logic.numbers import fraction_text as frac_text

# UPPAAL (and C-like) keywords plus TChecker's reserved words: never used as generated names.
RESERVED = frozenset(
    """
    bool int chan clock const urgent broadcast commit committed void meta scalar struct typedef
    return if else for while do break continue default case switch true false not and or imply
    forall exists sum select guard sync assign process state init trans system priority progress
    location edge event sync nop local then end provided invariant labels initial deadlock double
    string hybrid before_update after_update A E M
    """.split()
)


#: the largest clock constant of TChecker's zones (a bound c is stored as 2c + 1 in 32 bits, 2^30 − 1 is
#: taken by "infinity": measured with tck-liveness); UPPAAL's bounds are stored the same way
CLOCK_CONSTANT_LIMIT = 2**30 - 2


@dataclass(frozen=True)
class Scale:
    """Multiply every rational constant by `factor` (the LCM of their denominators) to get integers."""

    factor: int

    @classmethod
    def of(cls, values: Iterable[Fraction]) -> "Scale":
        return cls(math.lcm(1, *(Fraction(v).denominator for v in values)))

    def int(self, value: Fraction) -> int:
        """`value` in tool time units.

        Raises
        ------
        InputError
            the scaled constant exceeds `CLOCK_CONSTANT_LIMIT` (the model checkers could not read it).
        """
        scaled = Fraction(value) * self.factor
        if scaled.denominator != 1:  # cannot happen for values the scale was made of
            raise InputError("scale", f"constant {value} is not a multiple of 1/{self.factor}")
        if abs(scaled.numerator) > CLOCK_CONSTANT_LIMIT:
            times = f" times the time scale {self.factor} is {scaled.numerator}," if self.factor != 1 else " is"
            raise InputError(f"constant {frac_text(Fraction(value))}", f"{frac_text(Fraction(value))}{times} beyond "
                             f"{CLOCK_CONSTANT_LIMIT}, the largest clock constant TChecker and UPPAAL accept")
        return scaled.numerator

    def comment(self) -> str:
        if self.factor == 1:
            return "time scale 1: constants are the model's own (all integers)"
        return (f"time scale {self.factor}: every constant is the model's rational constant times "
                f"{self.factor} (LCM of denominators), so 1 model time unit = {self.factor} tool time units")


_BAD = re.compile(r"[^A-Za-z0-9_]+")


class Namer:
    """Hands out distinct identifiers for arbitrary names; the same name always gets the same one."""

    def __init__(self, taken: Iterable[str] = (), parent: "Namer | None" = None) -> None:
        self._taken = set(RESERVED) | set(taken)
        self._given: dict[tuple[str, str], str] = {}
        self._parent = parent

    def child(self) -> "Namer":
        """A namer for a nested scope (a template's locations): avoids every identifier given out so
        far, and the identifiers it gives are avoided by later ones of this namer (no shadowing)."""
        return Namer(self._taken, parent=self)

    def reserve(self, ident: str) -> str:
        """Claim an exact identifier the generator needs (fails if it is already taken)."""
        if ident in self._taken:
            raise ArgumentError("export", f"identifier {ident!r} is already taken")
        self._taken.add(ident)
        return ident

    def __call__(self, name: object, space: str = "", prefix: str = "") -> str:
        key = (space, str(name))
        if key in self._given:
            return self._given[key]
        base = prefix + _BAD.sub("_", str(name)).strip("_")
        if not base or not (base[0].isalpha() or base[0] == "_"):
            base = "n_" + base
        ident, k = base, 1
        while ident in self._taken:
            ident = f"{base}_{k}"
            k += 1
        self._taken.add(ident)
        if self._parent is not None:
            self._parent._taken.add(ident)
        self._given[key] = ident
        return ident

