"""Step 2 of the compiler: skeletons as minimized DNFs (docs/compiler.md §4).

The *skeleton* of an NNF formula is its Boolean structure with each maximal temporal subformula kept
as a symbol. Its DNF is a tuple of `Term`s: the positive and negative atoms a letter must have and
the temporal subformulas whose obligations are raised. Inconsistent terms (p and !p) are dropped,
and so is a term demanding a superset of another's demands (NNF is monotone: demanding less is
never worse).
"""
from __future__ import annotations

from typing import Iterable, NamedTuple, Sequence

from ...errors import CompileBudgetExceeded
from ...logic.ast import TRUE as TRUE_CONST
from ...logic.ast import And, Atom, Binary, Const, Formula, Not, Temporal

__all__ = ["Term", "TRUE_TERM", "EMPTY", "Skeletons"]

EMPTY: frozenset = frozenset()

#: at most this many DNF terms per skeleton (`CompileBudgetExceeded` beyond)
MAX_TERMS = 4096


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


def _flatten(f: Formula) -> list[Formula]:
    """The operands of the chain of `f`'s connective (&& or ||) rooted at `f`."""
    kind, out, stack = type(f), [], [f]
    while stack:
        g = stack.pop()
        if isinstance(g, Binary) and type(g) is kind:
            stack.append(g.right)
            stack.append(g.left)
        else:
            out.append(g)
    return out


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

    def __init__(self, max_terms: int = MAX_TERMS) -> None:
        self.max_terms = max_terms
        self.memo: dict[Formula, tuple[Term, ...]] = {}
        self.multi: dict[tuple[Formula, ...], tuple[Term, ...]] = {(): (TRUE_TERM,)}

    def of(self, f: Formula) -> tuple[Term, ...]:
        """The minimized DNF of the skeleton of `f` (an NNF formula)."""
        got = self.memo.get(f)
        if got is not None:
            return got
        # children first, without descending below temporal operators; a chain of && (of ||) is
        # one n-ary node, so its intermediate nodes cost nothing
        stack = [(f, False)]
        while stack:
            g, done = stack.pop()
            if g in self.memo:
                continue
            if isinstance(g, (Const, Atom, Not, Temporal)):
                self.memo[g] = self._leaf(g)
                continue
            parts = _flatten(g)
            if done:
                self.memo[g] = self._conjunction(parts) if isinstance(g, And) else self._disjunction(parts)
                continue
            stack.append((g, True))
            stack.extend((c, False) for c in parts if c not in self.memo)
        return self.memo[f]

    @staticmethod
    def _leaf(f: Formula) -> tuple[Term, ...]:
        if isinstance(f, Const):
            return (TRUE_TERM,) if f.value else ()
        if isinstance(f, Atom):
            return (Term(frozenset({f.name}), EMPTY, EMPTY),)
        if isinstance(f, Not):
            if not isinstance(f.arg, Atom):  # pragma: no cover - prepare() guarantees NNF
                raise TypeError("NNF negates atoms only")
            return (Term(EMPTY, frozenset({f.arg.name}), EMPTY),)
        return (Term(EMPTY, EMPTY, frozenset({f})),)

    def _check(self, terms: tuple[Term, ...]) -> tuple[Term, ...]:
        if len(terms) > self.max_terms:
            raise CompileBudgetExceeded(
                f"an argument has more than {self.max_terms} terms in disjunctive normal form "
                f"(a conjunction of disjunctions multiplies them)", {"terms": len(terms)}, limit=self.max_terms)
        return terms

    def _conjunction(self, parts) -> tuple[Term, ...]:
        """DNF of the conjunction of `parts` (all in `memo`); literals are gathered in one pass."""
        pos, neg, rest = set(), set(), []
        for f in parts:
            if isinstance(f, Atom):
                pos.add(f.name)
            elif isinstance(f, Not) and isinstance(f.arg, Atom):
                neg.add(f.arg.name)
            elif f != TRUE_CONST:
                rest.append(f)
        got: tuple[Term, ...] = () if pos & neg else (Term(frozenset(pos), frozenset(neg), EMPTY),)
        for f in rest:
            got = self._check(_conj(got, self.memo[f]))
        return got

    def _disjunction(self, parts) -> tuple[Term, ...]:
        return self._check(_minimal(t for f in parts for t in self.memo[f]))

    def all(self, fs: tuple[Formula, ...]) -> tuple[Term, ...]:
        """DNF of the conjunction of `fs`."""
        got = self.multi.get(fs)
        if got is None:
            for f in fs:
                self.of(f)
            got = self.multi[fs] = self._conjunction(fs)
        return got
