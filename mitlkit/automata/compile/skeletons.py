"""Step 2 of the compiler: skeletons as minimized DNFs (docs/compiler.md §4).

The *skeleton* of an NNF formula is its Boolean structure with each maximal temporal subformula kept
as a symbol. Its DNF is a tuple of `Term`s: the positive and negative atoms a letter must have and
the temporal subformulas whose obligations are raised. Inconsistent terms (p and !p) are dropped,
and so is a term demanding a superset of another's demands (NNF is monotone: demanding less is
never worse).
"""
from __future__ import annotations

from typing import Iterable, NamedTuple, Sequence

from ...logic.ast import And, Atom, Const, Formula, Not, Or, Temporal

__all__ = ["Term", "TRUE_TERM", "EMPTY", "Skeletons"]

EMPTY: frozenset = frozenset()


class Term(NamedTuple):
    """One DNF term of a skeleton: atoms that must hold, atoms that must not, obligations raised."""

    pos: frozenset
    neg: frozenset
    raised: frozenset


#: the term of `true`: demands nothing
TRUE_TERM = Term(EMPTY, EMPTY, EMPTY)


def _minimal(terms: Iterable[Term]) -> tuple[Term, ...]:
    """Drop duplicate terms and terms that demand a superset of another term's demands."""
    uniq = sorted(set(terms), key=lambda t: (len(t.pos) + len(t.neg) + len(t.raised), sorted(t.pos), sorted(t.neg),
                                             sorted(hash(g) for g in t.raised)))
    out: list[Term] = []
    for t in uniq:
        if not any(o.pos <= t.pos and o.neg <= t.neg and o.raised <= t.raised for o in out):
            out.append(t)
    return tuple(out)


def _conj(a: Sequence[Term], b: Sequence[Term]) -> tuple[Term, ...]:
    out = []
    for x in a:
        for y in b:
            pos, neg = x.pos | y.pos, x.neg | y.neg
            if pos & neg:
                continue
            out.append(Term(pos, neg, x.raised | y.raised))
    return _minimal(out)


class Skeletons:
    """DNF of the skeleton of NNF formulas, memoized (formulas are visited children first, so the
    depth of a formula never becomes recursion depth)."""

    def __init__(self) -> None:
        self.memo: dict[Formula, tuple[Term, ...]] = {}
        self.multi: dict[tuple[Formula, ...], tuple[Term, ...]] = {(): (TRUE_TERM,)}

    def of(self, f: Formula) -> tuple[Term, ...]:
        """The minimized DNF of the skeleton of `f` (an NNF formula)."""
        got = self.memo.get(f)
        if got is not None:
            return got
        if isinstance(f, Temporal):  # a symbol: its arguments are not part of the skeleton
            got = self.memo[f] = (Term(EMPTY, EMPTY, frozenset({f})),)
            return got
        # children first, without descending below temporal operators
        stack = [(f, False)]
        while stack:
            g, done = stack.pop()
            if g in self.memo:
                continue
            if done or isinstance(g, (Const, Atom, Not, Temporal)):
                self.memo[g] = self._node(g)
                continue
            stack.append((g, True))
            stack.extend((c, False) for c in g.children() if c not in self.memo)
        return self.memo[f]

    def _node(self, f: Formula) -> tuple[Term, ...]:
        if isinstance(f, Const):
            return (TRUE_TERM,) if f.value else ()
        if isinstance(f, Atom):
            return (Term(frozenset({f.name}), EMPTY, EMPTY),)
        if isinstance(f, Not):
            if not isinstance(f.arg, Atom):  # pragma: no cover - prepare() guarantees NNF
                raise TypeError("NNF negates atoms only")
            return (Term(EMPTY, frozenset({f.arg.name}), EMPTY),)
        if isinstance(f, Temporal):
            return (Term(EMPTY, EMPTY, frozenset({f})),)
        if isinstance(f, And):
            return _conj(self.memo[f.left], self.memo[f.right])
        if isinstance(f, Or):
            return _minimal(self.memo[f.left] + self.memo[f.right])
        raise TypeError(f"not in negation normal form: {type(f).__name__}")  # pragma: no cover

    def all(self, fs: tuple[Formula, ...]) -> tuple[Term, ...]:
        """DNF of the conjunction of `fs`."""
        got = self.multi.get(fs)
        if got is None:
            got = (TRUE_TERM,)
            for f in fs:
                got = _conj(got, self.of(f))
            self.multi[fs] = got
        return got
