"""Differential tests: the compiled automata accept a lasso word iff the reference semantics says it holds.

`compile_network(φ).accepts(w) == evaluate(φ, w)` on seeded random pairs (at least 3,000, by depth):
every generated formula is decided, through the network of components (which never builds the
product); the flat `compile_tba(φ)` is checked the same way on hand-picked adversarial families,
and agrees with the network on random words wherever its product stays within a small location
budget. A failure prints the formula, the word as JSON and the seed; replay with
`tests.support.generate.random_case(seed, depth)`.
"""
from __future__ import annotations

import json
import random
from collections import Counter
from fractions import Fraction as Fr

import pytest

from mitlkit.logic.ast import Always, Atom, Eventually, Interval, Next, Not, Release, Temporal, Until
from mitlkit.automata.compile import compile_tba
from mitlkit.automata.network import compile_network
from mitlkit.errors import CompileBudgetExceeded
from tests.support.generate import ENDS, OPERATORS, case_seed, random_case, random_formula, random_lasso_word
from mitlkit.logic.parser import parse
from mitlkit.logic.semantics import evaluate
from mitlkit.logic.words import LassoWord

SEED = 20261212
#: formulas per depth × words per formula: 1000 + 900 + 800 + 640 = 3340 pairs
CASES = {1: (250, 4), 2: (150, 6), 3: (100, 8), 4: (80, 8)}


#: flat automata larger than this are left to the network in the agreement test (a size, not a time)
FLAT_LOCATIONS = 2_000


def _disagreement(formula, word: LassoWord, expected: bool, got: bool, replay: str) -> str:
    return (f"{replay}\n  formula: {formula}\n  word: {json.dumps(word.to_json())}\n"
            f"  semantics: {expected}, automaton: {got}")


# -- the generators cover what the differential suite claims to cover ---------------------------

def test_generators_cover_every_operator_and_interval_kind():
    rng = random.Random(SEED)
    ops, kinds = Counter(), Counter()
    for _ in range(400):
        f = random_formula(rng, depth=3)
        for g in f.subformulas():
            ops[type(g).__name__] += 1
            if isinstance(g, Temporal):
                i = g.interval
                kinds[("bounded" if i.bounded else "unbounded", i.lo_closed, i.hi_closed, i.lo.denominator > 1
                       or (i.hi is not None and i.hi.denominator > 1))] += 1
    assert set(ops) >= {"Atom", "Const", "Not", "And", "Or", "Implies", "Iff", "Next", "Eventually", "Always",
                        "Until", "Release"}
    for lo_c in (True, False):
        for hi_c in (True, False):
            assert kinds[("bounded", lo_c, hi_c, True)] and kinds[("bounded", lo_c, hi_c, False)]
        assert kinds[("unbounded", lo_c, False, False)]
    assert len(OPERATORS) == 10


def test_generated_formulas_have_the_requested_depth_and_replay():
    def height(f):  # literals (p, !p, true, false) are the leaves
        if isinstance(f, Not) and isinstance(f.arg, Atom):
            return 0
        return 1 + max((height(c) for c in f.children()), default=-1)
    for depth in range(5):
        for n in range(20):
            f, ws = random_case(case_seed(SEED, depth, n), depth)
            assert height(f) == depth
            assert (f, ws) == random_case(case_seed(SEED, depth, n), depth)
            assert parse(str(f)) == f


def test_generated_words_hit_interval_ends_and_vary_density():
    rng = random.Random(SEED)
    on_end = dense = sparse = short_loop = long_loop = late_start = 0
    for _ in range(300):
        w = random_lasso_word(rng)
        n = len(w.prefix) + 2 * len(w.loop)
        times = [w.time(i) for i in range(n)]
        on_end += any(t - times[0] in ENDS[1:] for t in times[1:])
        letters = [w.letter(i) for i in range(n)]
        fill = sum(len(a) for a in letters) / (3 * n)
        dense += fill > 0.7
        sparse += fill < 0.3
        short_loop += w.shift < 1
        long_loop += w.shift > 4
        late_start += times[0] > 0
        assert all(isinstance(t, Fr) for t in times)
    assert min(on_end, dense, sparse, short_loop, long_loop, late_start) >= 15, (
        on_end, dense, sparse, short_loop, long_loop, late_start)


# -- random pairs ----------------------------------------------------------------------------------

@pytest.mark.slow
@pytest.mark.parametrize("depth", sorted(CASES))
def test_random_pairs(depth):
    n_formulas, n_words = CASES[depth]
    failures, outcomes = [], Counter()
    for n in range(n_formulas):
        seed = case_seed(SEED, depth, n)
        formula, words = random_case(seed, depth, n_words)
        net = compile_network(formula)
        for k, w in enumerate(words):
            expected, got = evaluate(formula, w), net.accepts(w)
            outcomes[expected] += 1
            if expected != got:
                failures.append(_disagreement(
                    formula, w, expected, got,
                    f"replay: random_case({seed}, {depth}, {n_words}) word {k}"))
    assert not failures, f"{len(failures)} disagreements at depth {depth}:\n" + "\n".join(failures[:10])
    assert min(outcomes.values()) > 0.1 * sum(outcomes.values())  # both verdicts are well represented


@pytest.mark.slow
@pytest.mark.parametrize("depth", [1, 2, 3])
def test_network_and_flat_automaton_agree_on_random_words(depth):
    """Where the flat product has at most FLAT_LOCATIONS locations (most formulas: the count is
    asserted), it accepts exactly the words the network accepts."""
    failures, compared, n_formulas = [], 0, 60
    for n in range(n_formulas):
        seed = case_seed(SEED + 3, depth, n)
        formula, words = random_case(seed, depth, 6)
        try:
            tba = compile_tba(formula, max_locations=FLAT_LOCATIONS)
        except CompileBudgetExceeded:
            continue
        compared += 1
        net = compile_network(formula)
        for k, w in enumerate(words):
            a, b = tba.accepts(w), net.accepts(w)
            if a != b:
                failures.append(f"random_case({seed}, {depth}, 6) word {k}: {formula}: flat {a}, network {b}")
    assert not failures, "\n".join(failures[:10])
    assert compared >= 0.8 * n_formulas


# -- adversarial families, by hand -------------------------------------------------------------------

def W(prefix, loop, shift) -> LassoWord:
    return LassoWord.periodic(prefix, loop, shift)


def _dense(prop, period=Fr(1, 2), n=4, extra=()):
    """`prop` at every position of a loop of n letters spaced `period` apart (plus `extra` props)."""
    return W([], [(k * period, [prop, *extra]) for k in range(n)], n * period)


ADVERSARIAL_WORDS = [
    _dense("p"),                                                     # obligations at every position
    _dense("p", Fr(1), 1),
    _dense("p", Fr(1, 4), 2),                                        # loop shorter than every interval
    W([], [(0, ["p"]), (1, ["q"])], 2),                              # answers exactly 1 later
    W([], [(0, ["p"]), (2, ["q"])], 3),                              # answers exactly 2 later
    W([], [(0, ["p"]), (Fr(1, 2), ["p"]), (2, ["q"]), (Fr(5, 2), ["q"])], 3),
    W([(0, ["p"])], [(3, ["q"])], 3),                                # q every 3: gaps larger than [1,2]
    W([(0, ["p"]), (1, [])], [(2, ["p", "q"]), (Fr(5, 2), ["r"])], 1),
    W([(0, [])], [(Fr(1, 2), ["q"]), (Fr(3, 2), ["p", "r"])], 2),
    W([(0, ["p", "q"]), (1, ["q"]), (2, ["q", "r"])], [(3, ["r"])], Fr(1, 2)),
    W([(Fr(1, 2), ["p"])], [(Fr(3, 2), ["q"]), (Fr(7, 2), ["p"])], 4),  # first time is not 0
    W([], [(0, ["p", "q", "r"])], Fr(1, 3)),
    W([], [(0, [])], 5),
    # p every 1/4 on [0, 7/4]: q at 2 and 7/2 leaves the p's in (1, 3/2) unanswered within [1,2] ...
    W([], [(Fr(k, 4), ["p"]) for k in range(8)] + [(2, ["q"]), (Fr(7, 2), ["q"])], 4),
    # ... and q at 2, 11/4, 7/2 answers every one of them (many obligations pending at once)
    W([], [(Fr(k, 4), ["p"]) for k in range(8)] + [(2, ["q"]), (Fr(11, 4), ["q"]), (Fr(7, 2), ["q"])], 4),
]

ADVERSARIAL_FORMULAS = [
    "G (p -> F[1,2] q)", "G (p -> F(1,2) q)", "G (p -> F[1,2] q) && F p", "G (p -> F[1,2) q)", "G (p -> F(1,2] q)",
    "G F[1,2] p", "G F(1,2) p", "F G[1,2] p",
    "G (p -> F[2,inf) q)", "G (p -> F(2,inf) q)", "G (p -> F[0,1] q)", "G (p -> F(0,1/2] q)",
    "F[1,2] q", "F(1,2) q", "G[0,2] !q", "G(0,2) p", "F[3,inf) r", "G[1/2,3/2] (p || q)",
    "X[1,2] q", "X(0,1) p", "X[1/2,1] p", "X(1,inf) q", "G X(0,1] p", "G (p -> X[1,2] q)", "!X[0,1] p",
    "p U[1,2] (q R[0,1] r)", "(p U[0,2] q) R[1,3] r", "p R(1,2) (q U[0,1] p)", "(q R[1/2,2] p) U(1,3] r",
    "G (p -> q U[1,2] r)", "G (p -> (q R[0,1] r))", "(p U[1,2] q) U[0,3] r", "p R[0,2] (q R(1,3) r)",
    "G[0,4] (p -> F[1,2] q)", "F[0,3] G[0,1] p", "G (F[0,1] p && F[0,1] q)", "G (p -> F[1,2] q) && G F p",
    "G (q -> F[1,2] (p && F[1/2,1] r))", "!(G (p -> F[1,2] q))", "G (p <-> F[1,2] q)",
]


@pytest.mark.parametrize("text", ADVERSARIAL_FORMULAS)
def test_adversarial(text):
    formula = parse(text)
    tba = compile_tba(formula)
    net = compile_network(formula)
    rng = random.Random(f"{SEED}:{text}")
    words = ADVERSARIAL_WORDS + [random_lasso_word(rng) for _ in range(40)]
    failures = []
    for k, w in enumerate(words):
        expected, got, got_net = evaluate(formula, w), tba.accepts(w), net.accepts(w)
        if not expected == got == got_net:
            got = f"{got} (network: {got_net})"
            where = f"hand word {k}" if k < len(ADVERSARIAL_WORDS) else \
                f"random word {k - len(ADVERSARIAL_WORDS)} of random.Random({SEED!r}:{text!r})"
            failures.append(_disagreement(formula, w, expected, got, where))
    assert not failures, "\n".join(failures[:10])


@pytest.mark.parametrize("depth", [1, 2, 3])
def test_temporal_nesting_of_u_in_r_and_r_in_u(depth):
    """Formulas of U, R, X, && and ||, `depth` levels deep, temporal nesting up to 2 (U in R, R in U)."""
    failures, n_formulas = [], 40
    for n in range(n_formulas):
        seed = case_seed(SEED + 1, depth, n)
        rng = random.Random(seed)
        formula = random_formula(rng, ("p", "q", "r"), depth, operators=("U", "R", "X", "and", "or"),
                                 p_temporal=0.85, max_temporal=2)
        tba = compile_network(formula)
        for k in range(6):
            w = random_lasso_word(rng)
            expected, got = evaluate(formula, w), tba.accepts(w)
            if expected != got:
                failures.append(_disagreement(formula, w, expected, got,
                                              f"replay: seed {seed}, depth {depth}, word {k}"))
    assert not failures, "\n".join(failures[:10])


def test_every_operator_and_interval_kind_is_compiled():
    """Each operator with each kind of interval end, on its own, against dense and sparse words."""
    rng = random.Random(SEED + 2)
    p, q = Atom("p"), Atom("q")
    build = {"X": lambda iv: Next(p, iv), "F": lambda iv: Eventually(p, iv), "G": lambda iv: Always(p, iv),
             "U": lambda iv: Until(q, p, iv), "R": lambda iv: Release(q, p, iv)}
    failures = []
    for op, make in build.items():
        for lo in (Fr(0), Fr(1, 2), Fr(1)):
            for hi in (None, Fr(3, 2), Fr(3)):
                for lo_closed in (True, False):
                    for hi_closed in ((False,) if hi is None else (True, False)):
                        formula = make(Interval(lo, hi, lo_closed, hi_closed))
                        tba = compile_tba(formula)
                        for w in ADVERSARIAL_WORDS + [random_lasso_word(rng, ("p", "q")) for _ in range(8)]:
                            expected, got = evaluate(formula, w), tba.accepts(w)
                            if expected != got:
                                failures.append(_disagreement(formula, w, expected, got,
                                                              f"operator {op}, seed {SEED + 2}"))
    assert not failures, "\n".join(failures[:10])
