"""An independent second oracle for the point-wise MITL semantics, compared with `mitlkit.evaluate`.

The oracle (`Oracle` below) is deliberately written unlike a "truth vector over canonical
positions": it is a memoised *recursive* evaluator `sat(φ, j)` over an explicit finite unrolling of
the lasso word, read straight from the definitions of docs/logic.md, "The reference semantics" (F, G and R are expanded into
their defining U form, X reads the next gap). It never folds a position back onto the canonical
loop; it only uses periodicity in the *argument* for why a finite scan is exact.

Notation: m = len(prefix), L = len(loop), P = shift, τ_m = time of the first loop entry,
c = the largest finite interval constant of φ (lower ends of unbounded intervals included),
d = temporal nesting depth of φ.

Facts about lasso words.
 (W1) Consecutive gaps from position m on are ≤ P: inside an iteration loop[r+1]−loop[r] < P
      (the loop's last time is < loop[0] + P), across the seam loop[0]+P−loop[-1] ≤ P.
 (W2) Positions ≥ m + K·L have time ≥ τ_m + K·P, so every position whose time is < τ_m + K·P lies
      in the first m + K·L positions (the unrolling of K iterations).
 (W3) Periodicity: for j ≥ m the suffix from j + L is the suffix from j with all times shifted by P.
      MITL only reads time *differences*, so sat(ψ, j) = sat(ψ, j+L) for every ψ and j ≥ m
      (induction on ψ).  [The oracle does not use this to compute; tests below check it.]

Exactness of the scans for `φ1 U_I φ2` at i.
 * I bounded: every witness j has τ_j − τ_i ≤ hi; the scan stops at the first j beyond hi
   (or at the first k where φ1 fails) — it is the definition, nothing is cut.
 * I unbounded ([a,∞) or (a,∞)): let J0 be the first j ≥ i with τ_j − τ_i ∈ I (exists: time
   diverges); I is upward closed, so every j ≥ J0 is in I. Let B = max(J0, m). Claim: if there is a
   witness, there is one < B + L.  If j ≥ B + L is a witness, take j' = j − t·L ∈ [B, B+L). Then
   j' ≥ J0 (in I), φ2(j') = φ2(j) by (W3) (j' ≥ m), and φ1 holds on [i, j') ⊆ [i, j). ∎
   So scanning j ∈ [i, B + L) is exact.

How far the unrolling must reach (the explicit bound). Let t ≥ the time of every position at
which some subformula is evaluated, and t* = max(t, τ_m).
 * X_I at i reads position i+1: time ≤ t* + P (if i+1 ≤ m its time ≤ τ_m; else (W1)).
 * bounded U at i evaluates positions with time ≤ τ_i + hi ≤ t + c and reads the time of the
   first position beyond, which is ≤ max(τ_m, τ_i + c + P) by (W1).
 * unbounded U at i: τ_{J0} ≤ max(τ_m, τ_i + a + P) (either J0 = i, or J0 − 1 ≥ m and (W1)
   applies to the gap before J0, or J0 ≤ m). Positions < B + L have time < time(B) + P, so
   ≤ t* + c + 2P.
 Each temporal level thus adds at most c + 2P to t*, and evaluating φ at position i touches only
 positions with time < T = max(τ_i, τ_m) + d·(c + 2P) + ε (ε > 0 only to make it strict). By (W2)
 K = ⌊(T − τ_m)/P⌋ + 1 iterations suffice: the unrolling holds m + K·L positions, and the oracle
 *fails loudly* (IndexError) instead of reading beyond it — so a wrong bound could not hide.
 With `extra = e` the unbounded scans run e more iterations ([i, B + (1+e)·L)); the bound grows by
 e·P per level. The result must not change (tested: that checks the exactness claim empirically).
"""
from __future__ import annotations

import random
from fractions import Fraction

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from mitlkit.logic.ast import (
    FALSE, TRUE, Always, And, Atom, Const, Eventually, Formula, Iff, Implies, Interval, Next, Not, Or,
    Release, Until,
)
from mitlkit.automata.compile.normal import prepare
from mitlkit.logic.normal import complement_pieces, simplify, to_nnf
from tests.support.generate import case_seed, random_case, random_formula, random_lasso_word
from mitlkit.logic.semantics import evaluate
from tests.support.strategies import formulas, intervals, lasso_words
from mitlkit.logic.words import LassoWord

F = Fraction


# ---------------------------------------------------------------------------------------------
# The independent oracle
# ---------------------------------------------------------------------------------------------
def _in(iv: Interval, d: Fraction) -> bool:
    """d ∈ iv, from the interval's fields (not `Interval.contains`)."""
    lo_ok = d > iv.lo or (iv.lo_closed and d == iv.lo)
    hi_ok = iv.hi is None or d < iv.hi or (iv.hi_closed and d == iv.hi)
    return lo_ok and hi_ok


def _beyond(iv: Interval, d: Fraction) -> bool:
    """Every difference ≥ d is outside iv (d past the upper end)."""
    return iv.hi is not None and (d > iv.hi or (d == iv.hi and not iv.hi_closed))


def _depth(f: Formula) -> int:
    kids = _kids(f)
    own = 1 if isinstance(f, (Next, Eventually, Always, Until, Release)) else 0
    return own + max((_depth(k) for k in kids), default=0)


def _kids(f: Formula) -> tuple:
    if isinstance(f, (Not, Next, Eventually, Always)):
        return (f.arg,)
    if isinstance(f, (And, Or, Implies, Iff, Until, Release)):
        return (f.left, f.right)
    return ()


def _largest_constant(f: Formula) -> Fraction:
    best = F(0)
    stack = [f]
    while stack:
        g = stack.pop()
        if isinstance(g, (Next, Eventually, Always, Until, Release)):
            iv = g.interval
            best = max(best, iv.lo if iv.hi is None else iv.hi)
        stack.extend(_kids(g))
    return best


class Oracle:
    """Exact point-wise truth of formulas on one lasso word, by recursion on a finite unrolling."""

    def __init__(self, word: LassoWord, extra: int = 0):
        self.word = word
        self.m, self.L, self.P = len(word.prefix), len(word.loop), word.shift
        self.tm = word.loop[0][0]
        self.extra = extra
        self.times: list[Fraction] = []
        self.letters: list[frozenset] = []
        self.memo: dict = {}
        self.keep: list = []  # keeps memoised formulas alive (memo is keyed by id)
        self.max_index = -1  # the largest position index ever read (for the bound test)

    # -- the unrolling ---------------------------------------------------------------------
    def _position_time(self, j: int) -> Fraction:
        if j < self.m:
            return self.word.prefix[j][0]
        k, r = divmod(j - self.m, self.L)
        return self.word.loop[r][0] + k * self.P

    def iterations_needed(self, f: Formula, i: int) -> int:
        t_i = self._position_time(i)
        T = max(t_i, self.tm) + _depth(f) * (_largest_constant(f) + (2 + self.extra) * self.P) + F(1, 1000)
        return int((T - self.tm) // self.P) + 1

    def _unroll(self, iterations: int) -> None:
        n = self.m + iterations * self.L
        for j in range(len(self.times), n):
            if j < self.m:
                t, a = self.word.prefix[j]
            else:
                k, r = divmod(j - self.m, self.L)
                t, a = self.word.loop[r][0] + k * self.P, self.word.loop[r][1]
            self.times.append(t)
            self.letters.append(a)

    def _t(self, j: int) -> Fraction:
        self.max_index = max(self.max_index, j)
        return self.times[j]  # IndexError = the argued bound is wrong

    # -- public ----------------------------------------------------------------------------
    def holds(self, f: Formula, i: int = 0) -> bool:
        self._unroll(self.iterations_needed(f, i))
        return self.sat(f, i)

    # -- the semantics ---------------------------------------------------------------------
    def sat(self, f: Formula, i: int) -> bool:
        key = (id(f), i)
        hit = self.memo.get(key)
        if hit is not None:
            return hit
        v = self._sat(f, i)
        self.memo[key] = v
        self.keep.append(f)
        return v

    def _sat(self, f: Formula, i: int) -> bool:
        if isinstance(f, Const):
            return bool(f.value)
        if isinstance(f, Atom):
            self._t(i)
            return f.name in self.letters[i]
        if isinstance(f, Not):
            return not self.sat(f.arg, i)
        if isinstance(f, And):
            return self.sat(f.left, i) and self.sat(f.right, i)
        if isinstance(f, Or):
            return self.sat(f.left, i) or self.sat(f.right, i)
        if isinstance(f, Implies):
            return (not self.sat(f.left, i)) or self.sat(f.right, i)
        if isinstance(f, Iff):
            return self.sat(f.left, i) == self.sat(f.right, i)
        if isinstance(f, Next):
            return _in(f.interval, self._t(i + 1) - self._t(i)) and self.sat(f.arg, i + 1)
        if isinstance(f, Until):
            return self._until(lambda k: self.sat(f.left, k), lambda k: self.sat(f.right, k), f.interval, i)
        if isinstance(f, Eventually):  # true U_I φ
            return self._until(lambda k: True, lambda k: self.sat(f.arg, k), f.interval, i)
        if isinstance(f, Always):  # ¬(true U_I ¬φ)
            return not self._until(lambda k: True, lambda k: not self.sat(f.arg, k), f.interval, i)
        if isinstance(f, Release):  # ¬(¬φ1 U_I ¬φ2)
            return not self._until(lambda k: not self.sat(f.left, k), lambda k: not self.sat(f.right, k),
                                   f.interval, i)
        raise TypeError(f"unknown formula {f!r}")

    def _until(self, l_at, r_at, iv: Interval, i: int) -> bool:
        """∃ j ≥ i: τ_j − τ_i ∈ iv, r_at(j), and l_at(k) for i ≤ k < j (scan bounds: module doc)."""
        t0 = self._t(i)
        if iv.hi is None:
            j0 = i
            while not _in(iv, self._t(j0) - t0):
                j0 += 1
            end = max(j0, self.m) + (1 + self.extra) * self.L
        else:
            end = None
        j = i
        while end is None or j < end:
            d = self._t(j) - t0
            if _beyond(iv, d):
                return False
            if _in(iv, d) and r_at(j):
                return True
            if not l_at(j):
                return False
            j += 1
        return False


def oracle(f: Formula, w: LassoWord, i: int = 0, extra: int = 0) -> bool:
    return Oracle(w, extra).holds(f, i)


def positions_of(w: LassoWord) -> list[int]:
    """0, the last prefix position, loop entry, loop end, the second and the third iteration."""
    m, L = len(w.prefix), len(w.loop)
    ps = {0, m, m + L - 1, m + L, m + L + (L - 1) // 2, m + 2 * L + L // 2, m + 3 * L - 1}
    if m:
        ps.add(m - 1)
    return sorted(ps)


COUNTS = {"hypothesis": 0, "seeded": 0, "hand": 0, "rewrites": 0}


def _compare(f: Formula, w: LassoWord, positions=None, bucket="seeded") -> None:
    orc = Oracle(w)
    for i in positions if positions is not None else positions_of(w):
        mine = orc.holds(f, i)
        theirs = evaluate(f, w, i)
        COUNTS[bucket] += 1
        assert mine == theirs, (
            f"disagreement at position {i}: oracle {mine}, evaluate {theirs}\n"
            f"formula: {f}\nword: {w.to_json()}"
        )


# ---------------------------------------------------------------------------------------------
# Hand-written cases: expected values computed by hand, checked against both evaluators
# ---------------------------------------------------------------------------------------------
p, q, r = Atom("p"), Atom("q"), Atom("r")


def iv(lo, hi=None, lc=True, hc=False) -> Interval:
    return Interval(F(lo), None if hi is None else F(hi), lc, hc)


def W(prefix, loop, shift) -> LassoWord:
    return LassoWord.periodic(prefix, loop, shift)


# times 0,1,2,3,...: p only at time 1 (prefix), then q forever at the loop 2,3,...
W_STEP = W([(0, []), (1, ["p"])], [(2, ["q"])], 1)
# loop of two letters, seam gap 2: times 0(p), 1(-), 3(p), 4(-), 6(p), ...
W_SEAM = W([], [(0, ["p"]), (1, [])], 3)
# one-letter loop {p}, period 1
W_PONLY = W([], [(0, ["p"])], 1)
# period 1/2 alternating p / q: p at 0, q at 1/2, p at 1, ...
W_ALT = W([], [(0, ["p"]), (F(1, 2), ["q"])], 1)
# q at times 0, 2, 4, ... ; p at the odd times 1, 3, 5, ... ; r only at time 3 (prefix)
W_R = W([(0, ["q"]), (1, ["p"]), (2, ["q"]), (3, ["p", "r"])], [(4, ["q"]), (5, ["p"])], 2)

HAND = [
    # interval ends exactly on timestamps (W_STEP: p at time 1 only)
    (Eventually(p, iv(1, 2)), W_STEP, 0, True),
    (Eventually(p, iv(1, 2, lc=False)), W_STEP, 0, False),
    (Eventually(p, iv(0, 1, hc=False)), W_STEP, 0, False),
    (Eventually(p, iv(0, 1, hc=True)), W_STEP, 0, True),
    (Eventually(p, iv(0, 1, lc=False, hc=True)), W_STEP, 1, False),  # (0,1] excludes j = i
    (Eventually(p, iv(0, 1)), W_STEP, 1, True),  # non-strict: j = i counts
    (Eventually(p, iv(1, None, lc=False)), W_STEP, 0, False),
    (Eventually(p, iv(1, None)), W_STEP, 0, True),
    (Always(q, iv(2, None)), W_STEP, 0, True),
    (Always(q, iv(1, None)), W_STEP, 0, False),
    (Always(q, iv(1, None, lc=False)), W_STEP, 0, True),
    (Always(Not(p), iv(0, 1)), W_STEP, 0, True),
    (Always(Not(p), iv(0, 1, hc=True)), W_STEP, 0, False),
    # U: left must hold on [i, j), not at j; the witness may be j = i
    (Until(Not(q), q, iv(2, 3)), W_STEP, 0, True),
    (Until(Not(q), q, iv(2, 3, lc=False)), W_STEP, 0, False),  # q at 3 but ¬q fails at 2
    (Until(FALSE, q, iv(0, 1)), W_STEP, 2, True),  # j = i, left vacuous
    (Until(FALSE, q, iv(0, 1, lc=False, hc=True)), W_STEP, 2, False),
    (Until(p, q, iv(0, None)), W_STEP, 0, False),  # ¬p at 0
    (Until(p, q, iv(0, None)), W_STEP, 1, True),
    (Until(p, q, iv(0, 1, lc=False)), W_STEP, 1, False),  # q at 2 is 1 later: open end
    # X across the loop seam (W_SEAM: times 0, 1, 3, 4, 6, ...)
    (Next(p, iv(2, 3)), W_SEAM, 1, True),
    (Next(p, iv(2, 3, lc=False)), W_SEAM, 1, False),
    (Next(p, iv(1, 2, lc=False, hc=True)), W_SEAM, 1, True),
    (Next(p, iv(0, 2)), W_SEAM, 1, False),
    (Next(p, iv(2, 3)), W_SEAM, 3, True),  # second seam
    (Next(p, iv(2, 3)), W_SEAM, 7, True),  # fourth seam
    (Next(TRUE, iv(0, 1)), W_SEAM, 0, False),  # gap 1 not in [0,1)
    (Next(Not(p), iv(0, 1, hc=True)), W_SEAM, 2, True),
    (Next(Not(p), iv(0, 1, hc=True)), W_SEAM, 1, False),
    (Not(Next(p, iv(0, 2))), W_SEAM, 1, True),  # ¬X: the gap (2) is outside the interval
    (Not(Next(p, iv(F(1, 2), 1, hc=True))), W_SEAM, 0, True),  # ¬X: gap 1 inside, ¬p at next
    # unbounded U/R/G on short loops
    (Always(p), W_PONLY, 0, True),
    (Always(p), W_PONLY, 5, True),
    (Eventually(q), W_PONLY, 0, False),
    (Until(p, q), W_PONLY, 3, False),
    (Release(q, p), W_PONLY, 0, True),  # q never releases, p forever
    (Release(q, Not(p), iv(1, None, lc=False)), W_PONLY, 0, False),
    (Release(q, Not(p), iv(0, 1)), W_PONLY, 0, False),
    (Always(Eventually(q, iv(0, F(1, 2), hc=True))), W_ALT, 0, True),
    (Always(Eventually(q, iv(0, F(1, 2)))), W_ALT, 0, False),  # at p positions q is exactly 1/2 later
    (Always(Eventually(q, iv(0, F(1, 2)))), W_ALT, 1, False),
    (Always(Or(p, q)), W_ALT, 0, True),
    (Always(Until(p, q, iv(F(1, 2), 1)), iv(0, None)), W_ALT, 0, False),  # at q positions p U needs p
    (Always(Implies(p, Until(p, q, iv(F(1, 2), 1)))), W_ALT, 0, True),
    (Eventually(And(p, q)), W_ALT, 4, False),
    # release: ¬φ2 at j is excused only by φ1 strictly before j (at some k in [i, j))
    (Release(p, q, iv(1, 2)), W_R, 0, False),  # ¬q at time 1, p only at time 1 itself, none before
    (Release(p, q, iv(2, 3)), W_R, 0, True),  # p at time 1 < 3 releases ¬q at time 3
    (Release(p, q, iv(2, 3)), W_R, 1, True),  # p at i itself releases
    (Release(r, q, iv(0, 1, lc=False, hc=True)), W_R, 2, False),
    (Release(r, Not(p), iv(1, None)), W_R, 1, False),  # ¬p fails at time 3, r only at 3 (not before)
    (Release(r, Not(p), iv(3, None)), W_R, 1, True),  # r at 3 (before time 4) releases everything
    (Release(r, Not(p), iv(3, None)), W_R, 4, False),  # after the prefix r never comes back
    # nested U in R in U (W_R from position 0, 1, 4 and in the loop)
    (Until(q, Release(p, Until(q, p, iv(0, 1, hc=True)), iv(0, 2)), iv(0, 2)), W_R, 0, True),
    # A = ¬p U[1,2) p holds exactly at the q (even) times; B = p R[1,inf) A fails at q times (¬A one
    # later, p not before), holds at p times (p at i releases); so ¬q U B is false at 0, true at 1
    (Until(Not(q), Release(p, Until(Not(p), p, iv(1, 2)), iv(1, None)), iv(0, None)), W_R, 0, False),
    (Until(Not(q), Release(p, Until(Not(p), p, iv(1, 2)), iv(1, None)), iv(0, None)), W_R, 1, True),
    (Until(Not(q), Release(p, Until(Not(p), p, iv(1, 2)), iv(1, None)), iv(0, None)), W_R, 6, False),
    (Release(Not(p), Until(Not(p), p, iv(1, 2)), iv(1, None)), W_R, 0, True),  # ¬p at i releases all
    (Until(p, Release(r, Until(q, p, iv(0, 1, hc=True)))), W_R, 4, True),
    (Until(p, Release(r, Until(q, p, iv(0, 1)))), W_R, 4, False),
]


@pytest.mark.parametrize("f, w, i, expected", HAND, ids=[f"{k}:{f}@{i}" for k, (f, _, i, _) in enumerate(HAND)])
def test_hand_cases(f, w, i, expected):
    assert oracle(f, w, i) == expected, "oracle disagrees with the hand-computed value"
    assert evaluate(f, w, i) == expected, "mitlkit.evaluate disagrees with the hand-computed value"
    COUNTS["hand"] += 1


@pytest.mark.parametrize("f, w, i, expected", HAND[:12] + HAND[20:31])
def test_hand_cases_all_positions(f, w, i, expected):
    _compare(f, w, bucket="hand")


# ---------------------------------------------------------------------------------------------
# Generated cases
# ---------------------------------------------------------------------------------------------
@pytest.mark.slow
@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(formulas(), lasso_words())
def test_oracle_agrees_with_evaluate_hypothesis(f, w):
    _compare(f, w, bucket="hypothesis")


@pytest.mark.slow
@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(formulas(max_leaves=14), lasso_words(max_prefix=2, max_loop=3), st.integers(0, 12))
def test_oracle_agrees_with_evaluate_hypothesis_larger(f, w, i):
    _compare(f, w, positions=[i, i + len(w.loop)], bucket="hypothesis")


@pytest.mark.parametrize("depth", [1, 2, 3, 4])
def test_oracle_agrees_with_evaluate_seeded_cases(depth):
    for index in range(60):
        f, words = random_case(case_seed(2026, depth, index), depth, n_words=3, max_temporal=None)
        for w in words:
            _compare(f, w)


@pytest.mark.parametrize("seed", range(8))
def test_oracle_agrees_with_evaluate_seeded_deep(seed):
    rng = random.Random(77_000 + seed)
    for _ in range(15):
        f = random_formula(rng, depth=rng.randint(3, 6), p_temporal=0.8, max_temporal=4)
        for _ in range(2):
            w = random_lasso_word(rng, max_prefix=3, max_loop=3)
            _compare(f, w)


# ---------------------------------------------------------------------------------------------
# Checks of the oracle itself (its argued bound and periodicity)
# ---------------------------------------------------------------------------------------------
@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(formulas(), lasso_words(max_prefix=3, max_loop=3))
def test_oracle_scan_bound_is_exact_and_periodic(f, w):
    """More iterations in the unbounded scans change nothing; truth is L-periodic from m on."""
    m, L = len(w.prefix), len(w.loop)
    base, wide = Oracle(w), Oracle(w, extra=2)
    for i in range(m + 2 * L):
        v = base.holds(f, i)
        assert v == wide.holds(f, i), f"extra scan iterations changed {f} at {i}"
        if i >= m:
            assert v == base.holds(f, i + L) == base.holds(f, i + 3 * L), f"not periodic: {f} at {i}"


def test_oracle_reads_within_its_bound_and_needs_it():
    """The unrolling bound is honoured, and a too short unrolling really is detected."""
    w = W([], [(0, ["p"]), (F(1, 2), ["p"]), (1, ["q"])], F(3, 2))
    f = Always(Eventually(q, iv(2, 3, hc=True)), iv(0, None))
    orc = Oracle(w)
    assert orc.holds(f, 0) is True
    assert orc.max_index < len(orc.times)
    short = Oracle(w)
    short._unroll(1)
    with pytest.raises(IndexError):
        short.sat(f, 0)



# ---------------------------------------------------------------------------------------------
# Review of mitlkit.logic.normal with the oracle: to_nnf and simplify preserve truth
# ---------------------------------------------------------------------------------------------
NNF_NODES = (Const, Atom, And, Or, Next, Until, Release)


def _assert_nnf(f: Formula) -> None:
    if isinstance(f, Not):
        assert isinstance(f.arg, Atom), f"negation of a non-atom {f} in NNF"
        return
    assert isinstance(f, NNF_NODES), f"{type(f).__name__} node {f} in NNF"
    for k in _kids(f):
        _assert_nnf(k)


def _compare_rewrites(f: Formula, w: LassoWord, positions) -> None:
    nnf, neg, simp = to_nnf(f), to_nnf(f, negate=True), simplify(f)
    _assert_nnf(nnf)
    _assert_nnf(neg)
    compiled = prepare(f)  # what mitlkit.automata.compile feeds the construction: simplify, to_nnf, simplify
    _assert_nnf(compiled)
    nnf_simp = simplify(nnf)  # the one simplifier keeps NNF
    _assert_nnf(nnf_simp)
    orc = Oracle(w)
    for i in positions:
        v = orc.holds(f, i)
        assert orc.holds(nnf, i) == v, f"to_nnf changed the truth of {f} at {i} on {w.to_json()}: {nnf}"
        assert orc.holds(neg, i) == (not v), f"to_nnf(negate) is not the negation of {f} at {i} on {w.to_json()}: {neg}"
        assert orc.holds(simp, i) == v, f"simplify changed the truth of {f} at {i} on {w.to_json()}: {simp}"
        assert orc.holds(compiled, i) == v, f"prepare changed {f} at {i} on {w.to_json()}: {compiled}"
        assert orc.holds(nnf_simp, i) == v, f"simplify(to_nnf) changed {f} at {i} on {w.to_json()}: {nnf_simp}"
        COUNTS["rewrites"] += 1


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(formulas(), lasso_words())
def test_nnf_and_simplify_preserve_truth_hypothesis(f, w):
    _compare_rewrites(f, w, positions_of(w))


@pytest.mark.parametrize("seed", range(4))
def test_nnf_and_simplify_preserve_truth_seeded(seed):
    rng = random.Random(91_000 + seed)
    for _ in range(40):
        f = random_formula(rng, depth=rng.randint(1, 5), p_const=0.25, max_temporal=3)
        w = random_lasso_word(rng)
        _compare_rewrites(f, w, positions_of(w))


@pytest.mark.parametrize("text", ["p U[1,2] q", "G[0,3] (p || F[1,2] q)", "X[1,2] p && (q R(0,1] r)", "!(p U q) -> r"])
def test_simplify_recognizes_complements(text):
    """φ && !φ and φ || !φ become false and true after `to_nnf`, where !φ is the dual of φ."""
    from mitlkit.logic.parser import parse

    g = parse(text)
    assert prepare(And(g, Not(g))) == FALSE and prepare(Or(g, Not(g))) == TRUE


@pytest.mark.parametrize("seed", range(2))
def test_simplify_stays_sound_on_complements(seed):
    """The rewrites keep every position's truth on formulas that mix subformulas with their negations."""
    rng = random.Random(92_000 + seed)
    for _ in range(25):
        g = random_formula(rng, depth=rng.randint(1, 4), p_const=0.1, max_temporal=2)
        h = random_formula(rng, depth=rng.randint(1, 3), p_const=0.1, max_temporal=2)
        w = random_lasso_word(rng)
        _compare_rewrites(Or(And(g, h), And(Not(g), Until(h, g, Interval()))), w, positions_of(w))
        _compare_rewrites(And(Or(g, Not(g)), Release(Not(h), h, Interval())), w, positions_of(w))


GRID = sorted({F(n, dnm) for dnm in (1, 2, 3, 4) for n in range(1, 10 * dnm)})


@settings(max_examples=120, deadline=None)
@given(intervals())
def test_complement_pieces_partition_the_positive_gaps(interval):
    pieces = complement_pieces(interval)
    assert len(pieces) <= 2
    for d in GRID + [interval.lo, interval.lo + F(1, 97)] + ([interval.hi, interval.hi + F(1, 97)] if interval.hi else []):
        if d <= 0:
            continue
        inside = [_in(x, d) for x in (interval, *pieces)]
        assert sum(inside) == 1, f"gap {d}: in {[str(x) for x, b in zip((interval, *pieces), inside) if b]}"


NEG_X = [
    # (I, gap to next position) with the gap exactly on an end; W_SEAM has gaps 1 (0->1) and 2 (1->3)
    (iv(0, 1), 0), (iv(0, 1, hc=True), 0), (iv(0, 1, lc=False), 0), (iv(1, 2), 0), (iv(1, 2, lc=False), 0),
    (iv(2, 3), 1), (iv(2, 3, lc=False), 1), (iv(1, 2), 1), (iv(1, 2, hc=True), 1), (iv(0, None, lc=False), 1),
    (iv(2, None, lc=False), 1), (iv(2, None), 1), (iv(F(1, 2), F(3, 2)), 0), (iv(F(5, 2), 4), 1),
]


@pytest.mark.parametrize("interval, i", NEG_X, ids=[f"{x}@{i}" for x, i in NEG_X])
@pytest.mark.parametrize("arg", [p, Not(p), TRUE, FALSE])
def test_negated_next_on_the_seam(interval, i, arg):
    f = Not(Next(arg, interval))
    gap = W_SEAM.time(i + 1) - W_SEAM.time(i)
    expected = not (_in(interval, gap) and (oracle(arg, W_SEAM, i + 1)))
    for g in (f, to_nnf(f), simplify(f), to_nnf(simplify(f))):
        assert oracle(g, W_SEAM, i) == expected, f"{g} at {i} (gap {gap})"
        assert evaluate(g, W_SEAM, i) == expected, f"{g} at {i} (gap {gap})"


SPARSE = W([(0, [])], [(5, ["p"])], 5)  # gaps 5


@pytest.mark.parametrize("f, expected", [
    (Eventually(TRUE, iv(0, 1, lc=False, hc=True)), False),  # no position 0 < d <= 1 later
    (Eventually(TRUE, iv(0, 1)), True),  # j = i
    (Eventually(TRUE, iv(6, None)), True),
    (Always(FALSE, iv(1, 2)), True),  # vacuous: no position at distance in [1,2]
    (Always(FALSE, iv(0, 1)), False),
    (Next(TRUE, iv(0, 5)), False),
    (Next(TRUE, iv(0, None, lc=False)), True),
    (Until(FALSE, p, iv(0, 5, hc=True)), False),
    (Until(TRUE, p, iv(5, 6)), True),
    (Release(FALSE, p, iv(0, 5)), False),  # ¬p at 0
    (Release(TRUE, FALSE, iv(1, 2)), True),
    (Implies(Eventually(TRUE, iv(1, 2)), FALSE), True),
    (Iff(Always(FALSE, iv(1, 2)), TRUE), True),
    (Not(Not(Eventually(TRUE, iv(1, 2)))), False),
])
def test_simplify_constants_on_a_sparse_word(f, expected):
    for g in (f, simplify(f), prepare(f), to_nnf(f)):
        assert oracle(g, SPARSE, 0) == expected, f"{g}"
        assert evaluate(g, SPARSE, 0) == expected, f"{g}"


# ---------------------------------------------------------------------------------------------
# Long intervals on dense words: windows that reach far past the loop's first iterations
# ---------------------------------------------------------------------------------------------
def _long_interval_formula(rng: random.Random, depth: int) -> Formula:
    """A random formula over p, q with every operator; interval ends up to 20 on a grid of 1/2 and 1/3."""

    def interval():
        lo = F(rng.choice([0, 0, 1, 2, 3, 5, 12]), rng.choice([1, 2, 3]))
        if rng.random() < 0.35:
            return Interval(lo, None, rng.random() < 0.7, False)
        return Interval(lo, lo + F(rng.randint(1, 8), rng.choice([1, 2, 3])), rng.random() < 0.7, rng.random() < 0.5)

    if depth == 0:
        r = rng.random()
        return Const(r < 0.5) if r < 0.06 else Atom(rng.choice("pq"))
    sub = lambda: _long_interval_formula(rng, rng.randint(0, depth - 1))  # noqa: E731
    op = rng.choice(["not", "and", "or", "implies", "iff", "X", "F", "G", "U", "R", "U", "F"])
    if op == "not":
        return Not(sub())
    if op in ("and", "or", "implies", "iff"):
        return {"and": And, "or": Or, "implies": Implies, "iff": Iff}[op](sub(), sub())
    if op in ("X", "F", "G"):
        return {"X": Next, "F": Eventually, "G": Always}[op](sub(), interval())
    return (Until if op == "U" else Release)(sub(), sub(), interval())


def _dense_word(rng: random.Random) -> LassoWord:
    """A lasso word whose period may be far below the interval ends (down to 1/20), prefix gaps up to 6."""
    t, entries = F(rng.choice([0, 0, 1])), []
    m, k = rng.randint(0, 6), rng.randint(1, 4)
    scale = rng.choice([F(1, 10), F(1, 4), F(1, 3), F(1, 2), F(1), F(2)])
    for n in range(m + k):
        if n:
            gap = rng.choice([F(1, 2), F(1), F(3, 2), F(2), F(1, 3)]) * scale
            t += gap * (rng.choice([1, 1, 30]) if n <= m else 1)  # some prefix gaps far above the period
        entries.append((t, frozenset(a for a in "pq" if rng.random() < 0.5)))
    shift = entries[-1][0] - entries[m][0] + rng.choice([F(1, 2), F(1), F(5, 2)]) * scale
    return LassoWord(tuple(entries[:m]), tuple(entries[m:]), shift)


@pytest.mark.parametrize("seed", range(30))
def test_oracle_agrees_with_evaluate_on_long_intervals_and_dense_words(seed):
    """The sweep's windows past the unrolling (bounded ones moved back by whole loop iterations)."""
    rng = random.Random(5_100 + seed)
    for _ in range(8):
        f = _long_interval_formula(rng, rng.randint(1, 3))
        w = _dense_word(rng)
        _compare(f, w)


SHORT_LOOP = W([], [(0, ["p"]), (F(1, 10), [])], F(1, 5))  # p at 0, 1/5, 2/5, ...; blanks at 1/10, 3/10, ...


@pytest.mark.parametrize("f, expected", [
    (Eventually(p, iv(1000, F(20001, 20), hc=True)), True),  # [1000, 1000.05]: p exactly at 1000
    (Eventually(p, iv(1000, F(20001, 20), lc=False, hc=True)), False),  # (1000, 1000.05]: no position
    (Eventually(p, iv(F(9999, 10), 1000)), False),  # [999.9, 1000): only the blank at 999.9
    (Eventually(p, iv(F(9999, 10), 1000, hc=True)), True),  # ... and p at 1000
    (Eventually(Not(p), iv(F(10001, 10), F(20003, 20))), True),  # the blank at 1000.1
    (Eventually(Not(p), iv(F(20001, 20), F(10001, 10))), False),  # [1000.05, 1000.1): none
    (Eventually(p, iv(1000, F(5001, 5), lc=False)), False),  # (1000, 1000.2): a period long, one blank
    (Eventually(p, iv(1000, F(5001, 5), lc=False, hc=True)), True),  # (1000, 1000.2]: p at 1000.2
    (Until(TRUE, q, iv(1000, 2000)), False),  # no q at all
    (Release(FALSE, Or(p, Next(p, iv(0, F(1, 5)))), iv(0, 1000, hc=True)), True),  # 5,000 periods
])
def test_hand_cases_far_past_a_short_loop(f, expected):
    assert oracle(f, SHORT_LOOP, 0) is expected
    assert evaluate(f, SHORT_LOOP, 0) is expected
    assert evaluate(f, SHORT_LOOP, 8) is expected  # position 8 (time 4/5) has position 0's suffix, shifted
