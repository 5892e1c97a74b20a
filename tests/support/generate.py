"""Seeded random MITL formulas and lasso timed words, for differential tests and benchmarks.

Test support, not part of the installed package: tests import `tests.support.generate` (pytest
puts the repository root on the path, see pyproject.toml), benchmarks add the root themselves.

Everything takes a `random.Random` and uses no global state, so `(seed, parameters)` replays a case.
Interval ends and timestamps share one grid of small rationals (multiples of 1/2, with some 1/3 and
1/4): timestamp differences then often fall exactly on interval ends, where strict and non-strict
bounds differ — the boundary cases a translator most easily gets wrong.
"""
from __future__ import annotations

import random
from fractions import Fraction
from typing import Sequence

from mitlkit.logic.ast import (
    FALSE, TRUE, Always, And, Atom, Eventually, Formula, Iff, Implies, Interval, Next, Not, Or, Release, Until,
)
from mitlkit.logic.words import LassoWord

F = Fraction

#: Interval ends: integers, halves and values equal to typical timestamp differences.
ENDS: tuple[Fraction, ...] = (F(0), F(1, 2), F(1), F(3, 2), F(2), F(5, 2), F(3), F(4))

#: Operator names `random_formula` chooses from (all of the AST's connectives).
OPERATORS: tuple[str, ...] = ("not", "and", "or", "implies", "iff", "X", "F", "G", "U", "R")
TEMPORAL: tuple[str, ...] = ("X", "F", "G", "U", "R")

#: Delays between consecutive positions: dense (1/4, 1/3, 1/2) to sparse (2, 3).
STEPS: tuple[Fraction, ...] = (F(1, 4), F(1, 3), F(1, 2), F(1, 2), F(1), F(1), F(3, 2), F(2), F(3))


def random_interval(rng: random.Random, ends: Sequence[Fraction] = ENDS, p_default: float = 0.15) -> Interval:
    """A random non-punctual interval: open/closed ends, bounded or not, ends drawn from `ends`."""
    if rng.random() < p_default:
        return Interval()
    lo = rng.choice(ends[:-1])
    lo_closed = rng.random() < 0.5
    if rng.random() < 0.3:
        return Interval(lo, None, lo_closed, False)
    hi = rng.choice([e for e in ends if e > lo])
    return Interval(lo, hi, lo_closed, rng.random() < 0.5)


def _leaf(rng: random.Random, atoms: Sequence[str], p_const: float) -> Formula:
    r = rng.random()
    if r < p_const:
        return TRUE if rng.random() < 0.5 else FALSE
    a = Atom(rng.choice(atoms))
    return Not(a) if r < p_const + 0.15 else a


def random_formula(
    rng: random.Random,
    atoms: Sequence[str] = ("p", "q", "r"),
    depth: int = 3,
    *,
    operators: Sequence[str] = OPERATORS,
    ends: Sequence[Fraction] = ENDS,
    p_const: float = 0.05,
    p_temporal: float = 0.6,
    max_temporal: int | None = None,
) -> Formula:
    """A random formula whose syntax tree has exactly `depth` operator levels above its leaves.

    Leaves are literals: atoms, negated atoms and (with probability `p_const`) true/false.

    Each level picks a temporal operator with probability `p_temporal` (when `operators` has one),
    else a Boolean connective; one operand of a binary node has depth − 1, the other a random
    smaller depth, so shapes vary while the depth is fixed (useful to break results down by it).
    `max_temporal` bounds the nesting of temporal operators (None: no bound); the levels beyond it
    are Boolean, which keeps deep formulas within reach of an automaton construction.
    """
    if depth < 0:
        raise ValueError("depth must be non-negative")
    if not atoms:
        raise ValueError("at least one atom is needed")
    temporal = [o for o in operators if o in TEMPORAL]
    boolean = [o for o in operators if o not in TEMPORAL]
    if not operators:
        raise ValueError("at least one operator is needed")

    def build(d: int, budget: int | None = max_temporal) -> Formula:
        if d == 0:
            return _leaf(rng, atoms, p_const)
        # just above the leaves `not` would only make another literal: use the other connectives
        bools = [o for o in boolean if o != "not"] if d == 1 and len(boolean) > 1 else boolean
        allowed = temporal if budget is None or budget > 0 else []
        pool = allowed if (allowed and (not bools or rng.random() < p_temporal)) else bools
        if not pool:
            raise ValueError("max_temporal leaves no operator: add a Boolean connective to `operators`")
        op = rng.choice(pool)
        if op in TEMPORAL and budget is not None:
            budget -= 1
        if op in ("not", "X", "F", "G"):
            arg = build(d - 1, budget)
            if op == "not":
                return Not(arg)
            cls = {"X": Next, "F": Eventually, "G": Always}[op]
            return cls(arg, random_interval(rng, ends))
        deep, shallow = build(d - 1, budget), build(rng.randrange(d), budget)
        left, right = (deep, shallow) if rng.random() < 0.5 else (shallow, deep)
        if op in ("U", "R"):
            cls = Until if op == "U" else Release
            return cls(left, right, random_interval(rng, ends))
        return {"and": And, "or": Or, "implies": Implies, "iff": Iff}[op](left, right)

    return build(depth)


def random_lasso_word(
    rng: random.Random,
    atoms: Sequence[str] = ("p", "q", "r"),
    *,
    max_prefix: int = 3,
    max_loop: int = 4,
    steps: Sequence[Fraction] = STEPS,
) -> LassoWord:
    """A random lasso word: short prefix, loop of 1..`max_loop` letters, rational times, shift > 0.

    Per word each atom gets a density (rare, half, frequent), so letters range from sparse to
    dense; one delay scale per word makes loops (period = shift) both shorter and longer than the
    intervals of `ENDS`. The first time is usually 0 and sometimes not.
    """
    if max_prefix < 0 or max_loop < 1:
        raise ValueError("max_prefix must be >= 0 and max_loop >= 1")
    density = {a: rng.choice((0.1, 0.5, 0.9)) for a in atoms}
    scale = rng.choice((F(1, 2), F(1), F(1), F(2)))  # dense, typical, sparse delays
    n_prefix = rng.randint(0, max_prefix)
    n_loop = rng.randint(1, max_loop)
    t = F(0) if rng.random() < 0.75 else rng.choice((F(1, 2), F(1), F(3)))
    entries = []
    for n in range(n_prefix + n_loop):
        if n:
            t += rng.choice(steps) * scale
        entries.append((t, frozenset(a for a in atoms if rng.random() < density[a])))
    span = entries[-1][0] - entries[n_prefix][0]
    shift = span + rng.choice(steps) * scale
    return LassoWord(tuple(entries[:n_prefix]), tuple(entries[n_prefix:]), shift)


def case_seed(seed: int, depth: int, index: int) -> int:
    """The seed of case `index` at `depth` in a run seeded `seed` (cases replay independently)."""
    return (seed * 1_000_003 + depth) * 1_000_003 + index


def random_case(
    seed: int, depth: int, n_words: int = 4, atoms: Sequence[str] = ("p", "q", "r"),
    max_temporal: int | None = 2,
) -> tuple[Formula, tuple[LassoWord, ...]]:
    """One differential case: a formula of `depth` and `n_words` words, all from `random.Random(seed)`.

    Temporal nesting is at most `max_temporal` (default 2; None: unbounded) so that the formula
    compiles in reasonable time; the remaining levels are Boolean.
    """
    rng = random.Random(seed)
    formula = random_formula(rng, atoms, depth, max_temporal=max_temporal)
    return formula, tuple(random_lasso_word(rng, atoms) for _ in range(n_words))


#: Intervals of `clashing_formula`: nested, overlapping and disjoint windows, open and closed ends.
CLASH_INTERVALS: tuple[Interval, ...] = (Interval(), Interval(F(0), F(2)), Interval(F(1), F(3)),
                                         Interval(F(0), F(1), True, False), Interval(F(1), F(2)))


def clashing_formula(rng: random.Random, atoms: Sequence[str] = ("p", "q")) -> Formula:
    """`G_I g && F_J !g` for a random literal or depth-1 formula g (unsatisfiable when J ⊆ I, up to
    g's own structure), with a third random G- or F-guarded conjunct now and then: a mix of
    satisfiable and unsatisfiable formulas for satisfiability checkers."""
    g = random_formula(rng, atoms, rng.choice((0, 1)), max_temporal=1)
    out: Formula = And(Always(g, rng.choice(CLASH_INTERVALS)), Eventually(Not(g), rng.choice(CLASH_INTERVALS)))
    if rng.random() < 0.4:
        h = random_formula(rng, atoms, 1, max_temporal=1)
        out = And(out, rng.choice((Always, Eventually))(h, rng.choice(CLASH_INTERVALS)))
    return out
