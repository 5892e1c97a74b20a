"""MITL formulas as frozen, hashable dataclasses, with exact rational intervals.

Binary connectives are kept binary (as parsed) so that printing and parsing round-trip exactly.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from fractions import Fraction
from typing import Iterator, Optional, Union

from ..errors import ArgumentError

Number = Union[int, Fraction]


@dataclass(frozen=True)
class Interval:
    """A non-punctual interval of non-negative rationals; `hi is None` means +infinity (always open)."""

    lo: Fraction = Fraction(0)
    hi: Optional[Fraction] = None
    lo_closed: bool = True
    hi_closed: bool = False

    def __post_init__(self) -> None:
        object.__setattr__(self, "lo", Fraction(self.lo))
        if self.hi is not None:
            object.__setattr__(self, "hi", Fraction(self.hi))
        if self.lo < 0:
            raise ArgumentError("interval", f"lower bound {self.lo} is negative")
        if self.hi is None:
            if self.hi_closed:
                raise ArgumentError("interval", "an interval unbounded above cannot be closed at infinity")
        elif not self.lo < self.hi:
            raise ArgumentError("interval", f"{self} is punctual or empty (MITL needs lo < hi)")

    @property
    def bounded(self) -> bool:
        return self.hi is not None

    @property
    def is_default(self) -> bool:
        """True for [0, inf), the interval of an operator written without one."""
        return self.lo == 0 and self.lo_closed and self.hi is None

    def contains(self, d: Number) -> bool:
        """Whether the time difference `d` lies in the interval."""
        if d < self.lo or (d == self.lo and not self.lo_closed):
            return False
        if self.hi is None:
            return True
        return d < self.hi or (d == self.hi and self.hi_closed)

    def above(self, d: Number) -> bool:
        """Whether `d` lies beyond the upper end (so every larger difference does too)."""
        return self.hi is not None and (d > self.hi or (d == self.hi and not self.hi_closed))

    def below(self, d: Number) -> bool:
        """Whether `d` lies before the lower end."""
        return d < self.lo or (d == self.lo and not self.lo_closed)

    def constants(self) -> tuple[Fraction, ...]:
        return (self.lo,) if self.hi is None else (self.lo, self.hi)

    def __str__(self) -> str:
        left = "[" if self.lo_closed else "("
        if self.hi is None:
            return f"{left}{_num(self.lo)},inf)"
        right = "]" if self.hi_closed else ")"
        return f"{left}{_num(self.lo)},{_num(self.hi)}{right}"


def _num(q: Fraction) -> str:
    return str(q.numerator) if q.denominator == 1 else f"{q.numerator}/{q.denominator}"


DEFAULT = Interval()


class Formula:
    """Base class of MITL formulas. Subclasses are frozen dataclasses."""

    def children(self) -> tuple["Formula", ...]:
        return ()

    def subformulas(self) -> Iterator["Formula"]:
        """All subformulas, children before parents (each distinct one once)."""
        seen: set[Formula] = set()
        stack: list[tuple[Formula, bool]] = [(self, False)]
        while stack:
            f, done = stack.pop()
            if done:
                if f not in seen:
                    seen.add(f)
                    yield f
                continue
            if f in seen:
                continue
            stack.append((f, True))
            for c in reversed(f.children()):
                stack.append((c, False))

    def atoms(self) -> frozenset[str]:
        return frozenset(f.name for f in self.subformulas() if isinstance(f, Atom))

    def intervals(self) -> tuple[Interval, ...]:
        return tuple(f.interval for f in self.subformulas() if isinstance(f, Temporal))

    def constants(self) -> tuple[Fraction, ...]:
        return tuple(c for i in self.intervals() for c in i.constants())

    def largest_constant(self) -> Fraction:
        return max(self.constants(), default=Fraction(0))

    def denominator_lcm(self) -> int:
        """LCM of the denominators of all constants: multiplying by it makes them integers."""
        return math.lcm(1, *(c.denominator for c in self.constants()))

    def temporal_depth(self) -> int:
        own = 1 if isinstance(self, Temporal) else 0
        return own + max((c.temporal_depth() for c in self.children()), default=0)

    def __str__(self) -> str:
        from .printer import to_text

        return to_text(self)


@dataclass(frozen=True)
class Const(Formula):
    value: bool


@dataclass(frozen=True)
class Atom(Formula):
    name: str


@dataclass(frozen=True)
class Not(Formula):
    arg: Formula

    def children(self) -> tuple[Formula, ...]:
        return (self.arg,)


@dataclass(frozen=True)
class Binary(Formula):
    left: Formula
    right: Formula

    def children(self) -> tuple[Formula, ...]:
        return (self.left, self.right)


@dataclass(frozen=True)
class And(Binary):
    pass


@dataclass(frozen=True)
class Or(Binary):
    pass


@dataclass(frozen=True)
class Implies(Binary):
    pass


@dataclass(frozen=True)
class Iff(Binary):
    pass


class Temporal(Formula):
    """A temporal operator; every one carries an interval."""

    interval: Interval


@dataclass(frozen=True)
class Next(Temporal):
    arg: Formula
    interval: Interval = field(default=DEFAULT)

    def children(self) -> tuple[Formula, ...]:
        return (self.arg,)


@dataclass(frozen=True)
class Eventually(Temporal):
    arg: Formula
    interval: Interval = field(default=DEFAULT)

    def children(self) -> tuple[Formula, ...]:
        return (self.arg,)


@dataclass(frozen=True)
class Always(Temporal):
    arg: Formula
    interval: Interval = field(default=DEFAULT)

    def children(self) -> tuple[Formula, ...]:
        return (self.arg,)


@dataclass(frozen=True)
class Until(Temporal):
    left: Formula
    right: Formula
    interval: Interval = field(default=DEFAULT)

    def children(self) -> tuple[Formula, ...]:
        return (self.left, self.right)


@dataclass(frozen=True)
class Release(Temporal):
    left: Formula
    right: Formula
    interval: Interval = field(default=DEFAULT)

    def children(self) -> tuple[Formula, ...]:
        return (self.left, self.right)


TRUE = Const(True)
FALSE = Const(False)

UNARY_TEMPORAL = (Next, Eventually, Always)
BINARY_TEMPORAL = (Until, Release)
