"""The exports read by a real TChecker: syntax, and the header's Büchi check against known answers.

TChecker (`tck-syntax`, `tck-liveness`) is looked up in `$MITLKIT_TCHECKER_BIN`, else in
`shared/bin` next to the checkout or one of its parent directories (`../shared/bin` for the main
checkout); without it every test here is skipped, saying so. Each file is checked with exactly the
command its header gives, so these tests also check that the header is right.

- every export kind passes `tck-syntax -c`;
- hand-derived lists (`SAT`, `UNSAT`, with the reason in a comment) of formulas whose TChecker
  verdict must be their satisfiability; the traps among them fail when a label of the Büchi list
  (position, nonzeno) or the zero-delay guard is removed, so each mechanism is needed;
- generated unsatisfiable `φ && !ψ`, ψ an equivalent rewrite of φ, and satisfiable φ with a
  lasso word that the reference semantics accepts (seeded, bounded);
- random WTSs with integer weights: `find_run` (mitlkit's discrete-time search) agrees with
  TChecker's dense-time check of the exported Büchi WTS and of the exported network WTS ⊗ TBA.
"""
from __future__ import annotations

import os
import random
import re
import subprocess
import tempfile
from fractions import Fraction
from pathlib import Path

import pytest

from mitlkit.automata.compile import compile_tba
from mitlkit.exporters import export_text
from mitlkit.logic import ast as A
from tests.support.generate import random_formula, random_lasso_word
from mitlkit.logic.normal import to_nnf
from mitlkit.logic.parser import parse
from mitlkit.logic.printer import to_text
from mitlkit.logic.semantics import evaluate
from mitlkit.systems.wts import WTS, Transition
from tests.support.paths import ROOT, tchecker_bin


BIN = tchecker_bin()
pytestmark = pytest.mark.skipif(BIN is None, reason="TChecker not found: set MITLKIT_TCHECKER_BIN or put it in ../shared/bin")

HEADER = re.compile(r"^# Büchi check: (tck-liveness -a \w+ -l (\S+)) FILE$", re.M)


class TChecker:
    """Runs TChecker on export texts; answers are cached per text for the module."""

    def __init__(self, directory: Path):
        self.dir = directory
        self.cache: dict[tuple, object] = {}

    def _file(self, text: str) -> str:
        fd, name = tempfile.mkstemp(suffix=".tck", dir=self.dir)
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(text)
        return name

    def syntax(self, text: str) -> None:
        out = subprocess.run([str(BIN / "tck-syntax"), "-c", self._file(text)], capture_output=True, text=True, timeout=60)
        assert out.returncode == 0 and "Syntax OK" in out.stdout, out.stderr

    @staticmethod
    def labels(text: str) -> list[str]:
        m = HEADER.search(text)
        assert m, "the header gives no tck-liveness command"
        return m.group(2).split(",")

    def cycle(self, text: str, labels: list[str] | None = None) -> bool:
        """The header's check (or the same check over other `labels`): CYCLE true?"""
        labels = self.labels(text) if labels is None else labels
        key = (text, tuple(labels))
        if key not in self.cache:
            algo = "ndfs" if len(labels) == 1 else "couvscc"
            out = subprocess.run([str(BIN / "tck-liveness"), "-a", algo, "-l", ",".join(labels), self._file(text)],
                                 capture_output=True, text=True, timeout=60)
            m = re.search(r"^CYCLE (true|false)$", out.stdout, re.M)
            assert m, out.stdout + out.stderr
            self.cache[key] = m.group(1) == "true"
        return self.cache[key]


@pytest.fixture(scope="module")
def tck(tmp_path_factory) -> TChecker:
    return TChecker(tmp_path_factory.mktemp("tchecker"))


_COMPILED: dict[str, object] = {}


def tba_of(text: str):
    if text not in _COMPILED:
        _COMPILED[text] = compile_tba(parse(text))
    return _COMPILED[text]


# -- hand-derived satisfiability (point-wise semantics: strictly increasing, diverging times) ------
SAT = [
    "p", "!p", "F[1,2] p", "G[0,3] !p", "G p", "G !p && G q",  # safety-only ones among them
    "F(0,1) p",                            # a position strictly between 0 and 1
    "F[0,1) p && !p",                      # p at a later position before time 1
    "p U[1,2] q", "G F[0,1] p", "G (p -> F[1,2] q)",
    "X[0,1) q",                            # the next position within less than 1, with q
    "X(1,2) q",
    "G[0,5] p && F[5,6] !p",               # !p in (5,6]
    "F[1/2,3/4] p", "G[0,1/3] !p && F[1/3,1/2] p",  # p in (1/3,1/2]
    "p R q", "p R[0,2] q", "G (p -> X !p)", "F p && F !p", "G[1,2] p && G[3,4] !p",
    "F[0,1] p && F[0,1] !p",               # two positions in [0,1]
    "G (F[0,1] p && F[0,1] !p)", "!p U[2,3] p", "F[1,2] (p && F[1,2] q)",
    "G[0,2) !p && F[2,3] p",               # p at exactly 2: G[0,2) is open at 2
    "F[0,1] (p && X[0,1) !p)", "G (p || q) && G !p",
    "F[3,4] p && G[0,3) !p",               # p at 3
    "p && X(0,1/2) p && G[1,2] !p", "G F[2,3] p", "q U(0,1) p",
    "G (p -> F(0,1/2] !p) && G F p", "F[1,2] p && G[0,1) !p && G(2,3] !p",
]
UNSAT = [
    "p && !p", "F[1,2] p && G[0,3] !p", "(p U[1,2] q) && G[1,3] !q", "F[0,1] p && G !p",
    "X[0,1) q && G(0,inf) !q",             # zero-delay trap: the next position is strictly later
    "X[0,1) q && G(0,1) !q",               # zero-delay trap: the next position lies in (0,1)
    "p && X[0,1) !p && G(0,1) p",          # zero-delay trap
    "G p && F !p", "G[0,2] p && F[1,2] !p",
    "F(1,2) p && G[1,2] !p", "F[1,2) p && G[1,2) !p", "F(1,2] p && G(1,2] !p",  # open/closed ends
    "G[0,1] !p && F[0,1] p", "F[0,1) p && G[0,1) !p",
    "F[1/2,3/4] p && G[1/2,3/4] !p", "F[1/3,2/3] p && G[0,1] !p", "G[0,1/2] !p && F[1/4,1/3] p",  # fractions
    "G F[0,1] p && F G !p", "F G p && G F !p", "G (p -> X[0,1] !p) && G p",
    "(p U q) && G !q", "(p U[0,1] q) && G[0,1] !q", "!(p R q) && G q",
    "G[0,3] p && F[2,3] !p", "F[2,3] p && G[0,5] !p", "G (p && !q) && F q",
    "X[1,2] p && X[3,4] p", "X(0,1) p && X[1,2] q", "X[0,1] p && X[0,1] !p",  # one next position
    "F[1,2] (p && q) && G[1,2] !q", "G (p -> F(0,1) !p) && G p",
    "G[1,inf) p && G[1,inf) !p",           # Zeno trap: only words with all positions before 1
    "G F[0,1] p && G[2,inf) !p",           # Zeno trap: only words with all positions before 2
    "G (q -> X[0,1/2) q) && q && G[1,inf) !q",  # Zeno trap: q-positions ever closer, all before 1
]
ZENO_TRAPS = ["G[1,inf) p && G[1,inf) !p", "G F[0,1] p && G[2,inf) !p", "G (q -> X[0,1/2) q) && q && G[1,inf) !q"]
POSITION_TRAPS = ["F[1,2] p && G[0,3] !p", "(p U[1,2] q) && G[1,3] !q", "F[0,1] p && G !p"]  # issue 13's
ZERO_DELAY_TRAPS = ["X[0,1) q && G(0,1) !q", "p && X[0,1) !p && G(0,1) p"]  # (the compiler empties X[0,1) q && G(0,inf) !q)


def x_zero_q_never_q():
    """X[0,1) q && G(0,inf) !q by hand: q after position 0 only at clock c == 0. No timed word has it."""
    from mitlkit.automata.tba import ClockConstraint as C, Edge, TimedBuchiAutomaton

    return TimedBuchiAutomaton(
        ("i", "n", "g"), {"i"}, ("c",),
        (Edge("i", "n"), Edge("n", "g", {"q"}, (), (C("c", "<", 1), C("c", "<=", 0))),
         Edge("g", "g", (), {"q"}), Edge("g", "g", {"q"}, (), (C("c", "<=", 0),))),
        {"q"}, ({"g"},), name="XqGnq")


def test_lists_are_large_enough():
    assert len(set(SAT)) >= 30 and len(set(UNSAT)) >= 30 and not set(SAT) & set(UNSAT)
    assert set(ZENO_TRAPS + POSITION_TRAPS + ZERO_DELAY_TRAPS) <= set(UNSAT)


@pytest.mark.parametrize("text", SAT)
def test_satisfiable(text, tck):
    assert tck.cycle(export_text(tba_of(text), "tchecker"))


@pytest.mark.parametrize("text", UNSAT)
def test_unsatisfiable(text, tck):
    assert not tck.cycle(export_text(tba_of(text), "tchecker"))


def test_every_trap_needs_its_mechanism(tck):
    """Without the label or guard that excludes them, the traps' non-words are found."""
    for text in ZENO_TRAPS:
        export = export_text(tba_of(text), "tchecker")
        assert tck.cycle(export, [x for x in tck.labels(export) if x != "nonzeno"]), text
    for text in POSITION_TRAPS:
        export = export_text(tba_of(text), "tchecker")
        assert tck.cycle(export, [x for x in tck.labels(export) if x != "position"]), text
    for text in ZERO_DELAY_TRAPS + ["by hand"]:
        export = export_text(x_zero_q_never_q() if text == "by hand" else tba_of(text), "tchecker")
        assert not tck.cycle(export), text
        loose = export.replace("{provided: Env_t>0}", "{}")
        assert loose != export and tck.cycle(loose), text


# -- every export kind passes tck-syntax ---------------------------------------------------------
def _two_agents():
    from mitlkit.automata.tba import Edge, TimedBuchiAutomaton
    from mitlkit.exporters.model import Agent, AgentNetwork

    def wts(name):
        return WTS(("a", "b"), {"a"}, {f"{name}_at_b"}, (("b", {f"{name}_at_b"}),),
                   (Transition("a", "a", 1, '["a", "a"]'), Transition("a", "b", 1, '["a", "a"]'),
                    Transition("b", "b", 1, '["b", "a"]'), Transition("b", "b", 1, '["b", "b"]'),
                    Transition("b", "a", 1, '["b", "b"]'), Transition("a", "b", 1, '["a", "b"]')), name)

    seen = TimedBuchiAutomaton(("w", "ok"), {"w"}, (), (Edge("w", "w"), Edge("w", "ok", {"r1_at_b"}), Edge("ok", "ok")),
                               {"r1_at_b"}, ({"ok"},), name="F_r1_at_b")
    never = TimedBuchiAutomaton(("n",), {"n"}, (), (Edge("n", "n", (), {"r2_at_b"}),), {"r2_at_b"}, (), name="G_not_r2_at_b")
    return AgentNetwork((Agent("r1", wts("r1"), seen, ("r2",)), Agent("r2", wts("r2"), never, ("r1",))), name="two")


def export_kinds():
    from mitlkit.scenario import load_scenario
    from mitlkit.synthesis.export import product_network
    from mitlkit.synthesis.planner import plan
    from mitlkit.systems.product import BuchiWTS

    wts = WTS.load(ROOT / "examples" / "wts_example.json")
    tiny = plan(load_scenario(ROOT / "examples" / "tiny.toml"))
    return {
        "tba": tba_of("G (green -> F[1/2,2] !green)"),
        "tba_generalized": tba_of("G F green && G F !green"),
        "tba_safety": tba_of("G[0,3] !green"),
        "tba_empty_acceptance": tba_of("X[0,1) q && G(0,inf) !q"),
        "wts": wts,
        "buchi_wts": BuchiWTS(wts, tba_of("F[2,5] green")).explore(),
        "buchi_wts_empty": BuchiWTS(wts, tba_of("G[0,3] !green")).explore(),
        "wts_x_tba": (wts, tba_of("G F[0,3] green")),
        "product_wts": _two_agents(),
        "plan_network": product_network(tiny),
    }


@pytest.mark.slow
def test_every_export_kind_passes_tck_syntax(tck):
    for kind, obj in export_kinds().items():
        for non_zeno in (False, True):
            text = export_text(obj, "tchecker", non_zeno=non_zeno)
            tck.syntax(text)
            assert "position" in tck.labels(text), kind


def test_small_networks_have_the_expected_verdicts(tck):
    """Hand-derived: in `_two_agents`, r1 can enter b only while r2 is in a, and r2 in a must follow
    r1 into b at the next step (its only move from a once r1 is in b). So "r1 reaches b and r2 never
    does" has no joint run, while "both reach b" and "r1 reaches b" (r2 unconstrained) have."""
    from mitlkit.exporters.model import Agent, AgentNetwork

    net = _two_agents()
    assert not tck.cycle(export_text(net, "tchecker"))

    def with_r2(spec):
        return AgentNetwork(tuple(Agent(a.name, a.wts, a.tba if a.name == "r1" else spec, a.neighbours) for a in net.agents), "two")

    assert tck.cycle(export_text(with_r2(tba_of("F r2_at_b")), "tchecker"))
    assert tck.cycle(export_text(with_r2(None), "tchecker"))
    wts = WTS.load(ROOT / "examples" / "wts_example.json")
    assert not tck.cycle(export_text((wts, tba_of("G !green")), "tchecker"))  # s0 is green at time 0
    assert tck.cycle(export_text((wts, tba_of("G F green")), "tchecker"))
    assert tck.cycle(export_text(wts, "tchecker"))  # a WTS has an infinite run


# -- generated formulas ------------------------------------------------------------------------
def _rewrite_here(f: A.Formula, rng: random.Random) -> A.Formula:
    """One equivalence at the root of f, chosen at random among those that apply (else f)."""
    options = []
    if isinstance(f, A.Eventually):
        options.append(A.Not(A.Always(A.Not(f.arg), f.interval)))
        if isinstance(f.arg, A.Or):
            options.append(A.Or(A.Eventually(f.arg.left, f.interval), A.Eventually(f.arg.right, f.interval)))
    if isinstance(f, A.Always):
        options.append(A.Not(A.Eventually(A.Not(f.arg), f.interval)))
        if isinstance(f.arg, A.And):
            options.append(A.And(A.Always(f.arg.left, f.interval), A.Always(f.arg.right, f.interval)))
    if isinstance(f, A.Until):
        options.append(A.Not(A.Release(A.Not(f.left), A.Not(f.right), f.interval)))
        if isinstance(f.right, A.Or):
            options.append(A.Or(A.Until(f.left, f.right.left, f.interval), A.Until(f.left, f.right.right, f.interval)))
    if isinstance(f, A.Release):
        options.append(A.Not(A.Until(A.Not(f.left), A.Not(f.right), f.interval)))
        if isinstance(f.right, A.And):
            options.append(A.And(A.Release(f.left, f.right.left, f.interval), A.Release(f.left, f.right.right, f.interval)))
    if isinstance(f, A.Next) and isinstance(f.arg, (A.And, A.Or)):
        options.append(type(f.arg)(A.Next(f.arg.left, f.interval), A.Next(f.arg.right, f.interval)))
    if isinstance(f, A.Not) and isinstance(f.arg, (A.And, A.Or)):
        dual = A.Or if isinstance(f.arg, A.And) else A.And
        options.append(dual(A.Not(f.arg.left), A.Not(f.arg.right)))
    if isinstance(f, A.Implies):
        options.append(A.Or(A.Not(f.left), f.right))
    if isinstance(f, A.And) and isinstance(f.right, A.Or):
        options.append(A.Or(A.And(f.left, f.right.left), A.And(f.left, f.right.right)))
    return rng.choice(options) if options and rng.random() < 0.7 else f


def rewrite(f: A.Formula, rng: random.Random) -> A.Formula:
    """An equivalent formula: equivalences applied bottom-up at random nodes, or the NNF."""
    if rng.random() < 0.2:
        return to_nnf(f)
    if isinstance(f, A.Not):
        f = A.Not(rewrite(f.arg, rng))
    elif isinstance(f, (A.Next, A.Eventually, A.Always)):
        f = type(f)(rewrite(f.arg, rng), f.interval)
    elif isinstance(f, (A.Until, A.Release)):
        f = type(f)(rewrite(f.left, rng), rewrite(f.right, rng), f.interval)
    elif isinstance(f, A.Binary):
        f = type(f)(rewrite(f.left, rng), rewrite(f.right, rng))
    return _rewrite_here(f, rng)


ATOMS = ("p", "q")


def _generated(seed: int, n: int, want_sat: bool):
    """(φ, formula to export) pairs: φ && !ψ for ψ a rewrite of φ, or φ with a word it accepts."""
    rng = random.Random(seed)
    out = []
    while len(out) < n:
        phi = random_formula(rng, ATOMS, rng.choice((2, 3)), max_temporal=2)
        if want_sat:
            words = [random_lasso_word(rng, ATOMS) for _ in range(60)]
            if any(evaluate(phi, w) for w in words):
                out.append((phi, phi))
            continue
        psi = rewrite(phi, rng)
        if psi == phi:
            continue
        words = [random_lasso_word(rng, ATOMS) for _ in range(8)]
        assert all(evaluate(phi, w) == evaluate(psi, w) for w in words), (to_text(phi), to_text(psi))  # the rewriter
        out.append((phi, A.And(phi, A.Not(psi))))
    return out


def _compile_small(f: A.Formula, limit: int = 400):
    """The TBA of f, or None when it would exceed `limit` locations (kept out: the test stays fast)."""
    from mitlkit.errors import BudgetExceeded

    try:
        return compile_tba(f, max_locations=limit)
    except BudgetExceeded:
        return None


@pytest.mark.slow
@pytest.mark.parametrize("want_sat", [False, True], ids=["unsat_phi_and_not_rewrite", "sat_with_lasso_word"])
def test_generated_formulas(want_sat, tck):
    checked = 0
    for phi, f in _generated(1313 + want_sat, 20, want_sat):
        tba = _compile_small(f)
        if tba is None:
            continue
        checked += 1
        assert tck.cycle(export_text(tba, "tchecker")) == want_sat, to_text(f)
    assert checked >= 15


# -- WTSs: mitlkit's discrete-time search and TChecker's dense-time check agree ----------------
def random_wts(rng: random.Random) -> WTS:
    n = rng.randint(2, 4)
    states = [f"s{k}" for k in range(n)]
    trans = [Transition(s, rng.choice(states), rng.randint(1, 3)) for s in states]
    trans += [Transition(rng.choice(states), rng.choice(states), rng.randint(1, 3)) for _ in range(rng.randint(0, 2))]
    labels = tuple((s, frozenset(a for a in ATOMS if rng.random() < 0.5)) for s in states)
    return WTS(tuple(states), {"s0"}, frozenset(ATOMS), labels, tuple(trans), "W")


def test_random_wts_check_agrees_with_tchecker(tck):
    from mitlkit.systems.emptiness import find_run
    from mitlkit.systems.product import BuchiWTS

    rng = random.Random(77)
    verdicts = []
    for _ in range(14):
        wts = random_wts(rng)
        f = random_formula(rng, ATOMS, 2, max_temporal=2, ends=tuple(Fraction(k, 2) for k in range(0, 9)))
        tba = _compile_small(f, 200)
        if tba is None:
            continue
        found = find_run(wts, tba) is not None
        graph = BuchiWTS(wts, tba).explore()
        assert tck.cycle(export_text(graph, "tchecker")) == found, (to_text(f), wts)
        assert tck.cycle(export_text((wts, tba), "tchecker")) == found, (to_text(f), wts)
        verdicts.append(found)
    assert len(verdicts) >= 10 and True in verdicts and False in verdicts


# -- the worked example of docs/exporters.md ---------------------------------------------------
def test_worked_example_composition(tck):
    """examples/lamp_with_spec.tck: a user's Lamp composed with the exported TBA of the negated
    property G (press -> F[0,2] light), as docs/exporters.md explains."""
    example = (ROOT / "mitlkit" / "examples" / "lamp_with_spec.tck").read_text(encoding="utf-8")
    tck.syntax(example)
    assert tck.labels(example) == ["accepting", "position", "nonzeno"]
    # the automaton and the gadget in the example are today's export, Env replaced by Lamp
    export = export_text(tba_of("!(G (press -> F[0,2] light))"), "tchecker")
    tail = export[export.index("# TBA "):].replace("sync:Env@read", "sync:Lamp@read")
    assert example.endswith(tail)
    # the lamp may light 3 time units after a press: some run violates the property
    assert tck.cycle(example)
    fast = example.replace("Lamp_x<=3", "Lamp_x<=2")
    assert fast.count("Lamp_x<=2") == 2 and not tck.cycle(fast)  # lighting within 2: every run satisfies it
