"""Certificates (`mitlkit.exporters.certificate`): the header's check answers whether every word
satisfies its formula, against the reference semantics; tampered letters and times change the answer.

Checked by the independent interpreter of tests/conftest.py (always) and by TChecker with the
header's own command when the binaries are found (tests/support/paths.py).
"""
from __future__ import annotations

import random
from fractions import Fraction

import pytest

from mitlkit.automata.network import compile_network
from mitlkit.errors import InputError
from mitlkit.exporters import export_certificate as export
from mitlkit.exporters.certificate import Certificate, Reader
from mitlkit.logic.parser import parse
from mitlkit.logic.semantics import evaluate
from mitlkit.logic.words import LassoWord
from tests.support.certificates import flip_letter, interpreter_cycle, scale_gaps, tchecker_cycle
from tests.support.generate import random_formula, random_lasso_word

F = Fraction


def word(letters: str, dt: Fraction = F(1), loop: int = 1) -> LassoWord:
    """A word with one position every `dt`, letters as `p,pq,,q`; the last `loop` repeat."""
    entries = [(k * dt, frozenset(s)) for k, s in enumerate(letters.split(","))]
    return LassoWord(tuple(entries[:-loop]), tuple(entries[-loop:]), loop * dt)


def verdicts(checks, cert: Certificate) -> set[bool]:
    text = export(cert, "tchecker")
    got = {interpreter_cycle(checks, text)}
    tck = tchecker_cycle(text)
    if tck is not None:
        got.add(tck)
    return got


HAND = [  # (formula, letters, expected): positions at 0, 1, 2, ...; the last letter repeats
    ("F[1,2] p", ",,p,", True), ("F[0,1] p", ",,p,", False), ("G F p", ",p", True), ("G F p", "p,", False),
    ("G (p -> F[0,1] q)", "p,q,", True), ("G (p -> F[0,1] q)", "p,,q,", False), ("p U[2,3] q", "p,p,q", True),
    ("X[1,2] q && G !p", ",q,", True), ("G[0,3] !q", "p,p,p,p,q", True), ("G[0,3] !q", "p,p,p,q", False),
]


@pytest.mark.parametrize("formula,letters,expected", HAND)
def test_hand_derived_certificates(checks, formula, letters, expected):
    w = word(letters)
    assert evaluate(parse(formula), w) == expected  # the reference agrees with the hand derivation
    assert verdicts(checks, Certificate("c", (Reader("a", compile_network(formula), w),))) == {expected}


def test_random_formulas_and_words_agree_with_the_reference(checks):
    rng = random.Random(20261224)
    seen = set()
    for _ in range(40):
        f = random_formula(rng, ("p", "q"), rng.randint(1, 3), max_temporal=2)
        w = random_lasso_word(rng, ("p", "q"), max_prefix=2, max_loop=3)
        expected = evaluate(f, w)
        seen.add(expected)
        assert verdicts(checks, Certificate("c", (Reader("a", compile_network(f), w),))) == {expected}, (str(f), w)
    assert seen == {True, False}


def test_several_readers_all_must_accept(checks):
    w1, w2 = word("p,,p,"), word(",q,,q")
    good, bad = "F[0,1] p", "G q"
    both = Certificate("c", (Reader("a1", compile_network(good), w1), Reader("a2", compile_network("F[1,2) q"), w2)))
    assert verdicts(checks, both) == {True}
    one_fails = Certificate("c", (Reader("a1", compile_network(good), w1), Reader("a2", compile_network(bad), w2)))
    assert verdicts(checks, one_fails) == {False}


def test_tampered_letters_and_times_are_read(checks):
    """Each single flipped letter and stretched times give the reference's answer on the changed word."""
    f, w = parse("F[1,2] p && G (p -> F[0,1] q)"), word(",,p,q,")
    text = export(Certificate("c", (Reader("a", compile_network(f), w),)), "tchecker")
    assert interpreter_cycle(checks, text) and tchecker_cycle(text) in (True, None)
    letters = [w.letter(k) for k in range(4)]
    failing = 0
    for j in range(4):
        for p in ("p", "q"):
            changed = list(letters)
            changed[j] = letters[j] ^ {p}
            expected = evaluate(f, LassoWord(tuple((F(k), changed[k]) for k in range(3)), ((F(3), changed[3]),), F(1)))
            tampered = flip_letter(text, j, f"a_{p}")
            assert interpreter_cycle(checks, tampered) == expected and tchecker_cycle(tampered) in (expected, None)
            failing += not expected
    assert failing >= 2
    stretched = scale_gaps(text, 2)  # positions at 0, 2, 4, ...: p comes too late
    assert not evaluate(f, LassoWord(tuple((F(2 * k), letters[k]) for k in range(3)), ((F(6), letters[3]),), F(2)))
    assert not interpreter_cycle(checks, stretched) and tchecker_cycle(stretched) in (False, None)


def test_readers_must_share_positions():
    with pytest.raises(InputError, match="positions differ"):
        Certificate("c", (Reader("a", compile_network("p"), word("p,")), Reader("b", compile_network("p"),
                                                                               word("p,", dt=F(2)))))


@pytest.mark.parametrize("formula,letters,expected",
                         [h for h in HAND if not any(c.acceptance for c in compile_network(h[0]).components)])
def test_uppaal_certificate_of_safety_formulas_is_exact(checks, formula, letters, expected):
    """Safety components only: the certificate's `E[] not deadlock` answers the word's satisfaction."""
    text = export(Certificate("c", (Reader("a", compile_network(formula), word(letters)),)), "uppaal")
    doc = checks.check_uppaal(text)
    assert [formula for formula, _ in doc.queries] == ["E[] not deadlock"]
    assert checks.UppaalInterpreter(doc).query("E[] not deadlock") == expected


def test_uppaal_certificate_parses(checks):
    cert = Certificate("c", (Reader("a", compile_network("G (p -> F[0,1] q) && G F p"), word("p,q")),))
    doc = checks.check_uppaal(export(cert, "uppaal"))
    assert doc.queries
