"""The Büchi WTS `T ⊗ A` (paper Def. buchi_WTS): scaling, capping, steps, explicit graphs, several automata."""
from __future__ import annotations

import random
from fractions import Fraction as F

import pytest

from mitlkit.automata.tba import ClockConstraint as CC, Edge, TimedBuchiAutomaton as TBA
from mitlkit.errors import InputError, SearchBudgetExceeded
from mitlkit.systems.product import INF, BuchiWTS, BuchiWTSGraph, GraphEdge
from mitlkit.systems.wts import WTS, Transition, TransitionSystem
from tests.support.paths import WTS_EXAMPLE

EXAMPLE = WTS_EXAMPLE


def paper_tba(c1=2, c2=5) -> TBA:
    """The paper's TBA for F[c1,c2] green (Example ex:example_1), edge-labelled."""
    c = "c"
    return TBA(
        ("q0", "q1", "q2"), {"q0"}, (c,),
        (Edge("q0", "q0", constraints=(CC(c, "<=", c2),)),
         Edge("q0", "q2", constraints=(CC(c, "<", c1),), resets={c}),
         Edge("q0", "q2", constraints=(CC(c, ">", c2),), resets={c}),
         Edge("q0", "q1", positive={"green"}, constraints=(CC(c, ">=", c1), CC(c, "<=", c2)), resets={c}),
         Edge("q1", "q1", resets={c}),
         Edge("q2", "q2", resets={c})),
        ap={"green"}, acceptance=({"q1"},), name="F25")


@pytest.fixture(scope="module")
def fig1() -> WTS:
    return WTS.load(EXAMPLE)


def test_scale_caps_and_initial_states(fig1):
    p = BuchiWTS(fig1, paper_tba())
    assert p.scale == 2  # weights 1, 1.5, 2, 0.5
    assert p.automata[0].caps == (10,)  # largest constant 5, scaled
    init = sorted(p.decode(c) for c in p.initial_codes())
    # position 0 reads {green} at c = 0: wait in q0, or (c < 2) give up to q2; q1 needs c >= 2
    assert init == [("s0", (("q0", (F(0),)),)), ("s0", (("q2", (F(0),)),))]


def test_successors_follow_the_definition(fig1):
    p = BuchiWTS(fig1, paper_tba())
    start = next(c for c in p.initial_codes() if p.decode(c)[1][0][0] == "q0")
    succ = sorted({p.decode(c) for c in p.successor_codes(start)})
    # s0 -1-> s1 (label {}): c = 1; q0 loop (c <= 5) or q0 -> q2 (c < 2, reset); q1 needs green
    assert succ == [("s1", (("q0", (F(1),)),)), ("s1", (("q2", (F(0),)),))]
    assert sorted(p.weighted_successors(start)) == sorted((c, 2) for c in set(p.successor_codes(start)))
    steps = p.steps(start, p.successor_codes(start)[0])
    assert steps == [(None, 2)]


def test_clock_capped_to_infinity(fig1):
    """A clock never reset (no reset on q0's loop) passes the cap and becomes INF; states stay finite."""
    tba = TBA(("q",), {"q"}, ("x",), (Edge("q", "q"), Edge("q", "q", positive={"green"}, constraints=(CC("x", "<", 1),))),
              ap={"green"}, acceptance=({"q"},))
    g = BuchiWTS(fig1, tba).explore()
    vals = {st[1][0][1][0] for st in g.product_states}
    assert INF in vals
    assert all(v == INF or v <= 1 for v in vals)
    assert len(g.states) < 20


def test_explicit_graph_is_consistent(fig1):
    g = BuchiWTS(fig1, paper_tba()).explore()
    assert isinstance(g, BuchiWTSGraph)
    names = set(g.states)
    assert len(names) == len(g.states) == len(g.product_states)
    assert g.initial <= names and len(g.initial) == 2
    for e in g.edges:
        assert isinstance(e, GraphEdge) and e.source in names and e.target in names and e.weight > 0
    assert g.weights() and set(g.weights()) <= {F(1), F(3, 2), F(2), F(1, 2)}
    (acc,) = g.acceptance
    assert acc and all("|q1" in n for n in acc)
    for n, st in zip(g.states, g.product_states):
        assert g.label(n) == fig1.label(st[0])
    js = g.to_json()
    assert len(js["states"]) == len(g.states) and js["time_scale"] == 2
    w = g.to_wts()
    assert isinstance(w, WTS) and len(w.states) == len(g.states)
    with pytest.raises(SearchBudgetExceeded):
        BuchiWTS(fig1, paper_tba()).explore(max_states=3)


def test_product_is_a_transition_system(fig1):
    p = BuchiWTS(fig1, paper_tba())
    assert isinstance(p, TransitionSystem)
    c = p.initial_states()[0]
    assert p.label(c) == frozenset({"green"})
    assert all(w in (F(1),) for _, _, w in p.successors(c))


def test_invariants_prune_states(fig1):
    """An invariant x <= 1 on the only location: the run must reset x before it exceeds 1."""
    tba = TBA(("q",), {"q"}, ("x",), (Edge("q", "q", positive={"green"}, resets={"x"}), Edge("q", "q", negative={"green"})),
              ap={"green"}, invariants={"q": (CC("x", "<=", 1),)})
    g = BuchiWTS(fig1, tba).explore()
    # s0 -1-> s1 is fine (x = 1), s1 -> s2 / s1 -> s0 push x above 1 without a reset
    assert {st[0] for st in g.product_states} == {"s0", "s1"}
    assert all(not (e.source.startswith("s1") and e.target.startswith("s")) for e in g.edges)


def test_time_scale_errors(fig1):
    with pytest.raises(InputError, match="time_scale"):
        BuchiWTS(fig1, paper_tba(), time_scale=0)
    p = BuchiWTS(fig1, paper_tba(), time_scale=1)  # weight 1.5 is not a multiple of 1
    with pytest.raises(InputError, match="weight 3/2"):
        p.explore()
    with pytest.raises(InputError, match="constant"):
        BuchiWTS(fig1, paper_tba(F(1, 3), 5), time_scale=2)
    assert BuchiWTS(fig1, paper_tba(F(1, 3), 5)).scale == 6


class Grid:
    """An implicit WTS (never enumerated): a torus of n×n cells, moving one step right or down."""

    def __init__(self, n: int):
        self.n = n

    def initial_states(self):
        return [(0, 0)]

    def label(self, s):
        return frozenset({"goal"}) if s == (self.n - 1, self.n - 1) else frozenset()

    def successors(self, s):
        x, y = s
        return [("right", ((x + 1) % self.n, y), F(1)), ("down", (x, (y + 1) % self.n), F(1, 2))]


def test_implicit_systems_need_a_time_scale_only_for_fractions():
    tba = paper_tba(1, 3)
    p = BuchiWTS(Grid(3), tba)  # no weights() to inspect: scale from the automaton
    assert p.scale == 1
    with pytest.raises(InputError, match="time_scale"):
        p.explore()
    g = BuchiWTS(Grid(3), tba, time_scale=2).explore()
    assert len(g.states) > 9


class Pair:
    """A two-agent implicit product: each agent walks its own 2-cycle, both move together."""

    def initial_states(self):
        return [("a0", "b0")]

    def label(self, s):
        return frozenset(x for x in s if x in ("a1", "b1"))

    def successors(self, s):
        a = {"a0": "a1", "a1": "a0"}[s[0]]
        b = {"b0": "b1", "b1": "b0"}[s[1]]
        return [("go", (a, b), F(1)), ("stay", (s[0], b), F(1))]


def test_two_automata_with_projections():
    def ev(p):
        return TBA(("w", "d"), {"w"}, (), (Edge("w", "w"), Edge("w", "d", positive={p}), Edge("d", "d")),
                   ap={p}, acceptance=({"d"},), name=f"F{p}")

    seen = {}

    def proj(i):
        def f(joint):
            seen[i] = joint
            return {joint[i]}
        return f

    p = BuchiWTS(Pair(), [ev("a1"), ev("b1")], [proj(0), proj(1)])
    assert p.full_mask == 0b11
    g = p.explore()
    assert seen[0] and seen[1]
    assert len(g.acceptance) == 2
    for st in g.product_states:
        (qa, _), (qb, _) = st[1]
        assert len(st[1]) == 2
    both = [n for n in g.states if n in g.acceptance[0] and n in g.acceptance[1]]
    assert both  # some reachable state has discharged both eventualities
    with pytest.raises(InputError, match="projections"):
        BuchiWTS(Pair(), [ev("a1"), ev("b1")], [proj(0)])


def test_subset_letters_ignores_negative_literals(fig1):
    never_green = TBA(("q",), {"q"}, (), (Edge("q", "q", negative={"green"}),), ap={"green"})
    assert BuchiWTS(fig1, never_green).initial_codes() == []  # s0 is green
    assert len(BuchiWTS(fig1, never_green, subset_letters=True).initial_codes()) == 1


# -- a naive reference product over exact rationals, straight from the definition ----------------
def _naive(ts: WTS, tba: TBA):
    cmax = tba.largest_constant_per_clock()

    def cap(v):
        return {c: (INF if x == INF or x > cmax[c] else x) for c, x in v.items()}

    def fire(q, v, letter):
        out = []
        for e in tba.out_edges(q):
            if e.reads(letter) and e.clocks_allow(v):
                v2 = {c: (F(0) if c in e.resets else x) for c, x in v.items()}
                if all(k.holds(v2[k.clock]) for k in tba.invariant(e.target)):
                    out.append((e.target, tuple(v2[c] for c in tba.clocks)))
        return out

    init = set()
    for s in ts.initial_states():
        for q in tba.initial:
            init |= {(s, (r,)) for r in fire(q, {c: F(0) for c in tba.clocks}, ts.label(s))}
    seen, stack, edges = set(init), list(init), set()
    while stack:
        s, ((q, nu),) = stack.pop()
        for _, t, w in ts.successors(s):
            v = cap({c: x + w for c, x in zip(tba.clocks, nu)})
            if not all(k.holds(v[k.clock]) for k in tba.invariant(q)):
                continue
            for r in fire(q, v, ts.label(t)):
                n = (t, (r,))
                edges.add(((s, ((q, nu),)), n, w))
                if n not in seen:
                    seen.add(n)
                    stack.append(n)
    return seen, edges


def _random_wts(rng: random.Random) -> WTS:
    n = rng.randint(1, 4)
    states = [f"s{i}" for i in range(n)]
    trans = []
    for s in states:
        for t in rng.sample(states, rng.randint(1, n)):
            trans.append(Transition(s, t, rng.choice([F(1, 2), F(1), F(3, 2), F(2), F(3)])))
    labels = [(s, frozenset(p for p in ("p", "q") if rng.random() < 0.5)) for s in states]
    return WTS(tuple(states), frozenset({"s0"}), frozenset({"p", "q"}), tuple(labels), tuple(trans))


def _random_tba(rng: random.Random) -> TBA:
    locs = [f"l{i}" for i in range(rng.randint(1, 3))]
    clocks = ["x", "y"][: rng.randint(1, 2)]
    ops = ("<", "<=", ">", ">=", "==")
    edges = [Edge(q, rng.choice(locs), resets={c for c in clocks if rng.random() < 0.5}) for q in locs]
    for _ in range(rng.randint(2, 6)):
        cs = tuple(CC(rng.choice(clocks), rng.choice(ops), rng.choice([F(0), F(1, 2), F(1), F(2), F(3)]))
                   for _ in range(rng.randint(0, 2)))
        pos = {p for p in ("p", "q") if rng.random() < 0.3}
        neg = {p for p in ("p", "q") if p not in pos and rng.random() < 0.2}
        edges.append(Edge(rng.choice(locs), rng.choice(locs), pos, neg, cs, {c for c in clocks if rng.random() < 0.4}))
    inv = {q: (CC(rng.choice(clocks), rng.choice(("<", "<=")), rng.choice([F(1), F(2), F(3)])),)
           for q in locs if rng.random() < 0.3}
    return TBA(tuple(locs), {locs[0]}, tuple(clocks), tuple(edges), {"p", "q"}, ({locs[-1]},), inv)


@pytest.mark.parametrize("seed", range(60))
def test_product_matches_naive_definition(seed):
    rng = random.Random(seed)
    ts, tba = _random_wts(rng), _random_tba(rng)
    states, edges = _naive(ts, tba)
    g = BuchiWTS(ts, tba).explore()
    assert set(g.product_states) == states
    by_name = dict(zip(g.states, g.product_states))
    assert {(by_name[e.source], by_name[e.target], e.weight) for e in g.edges} == edges


def test_wts_from_toml_and_validation(tmp_path, fig1):
    f = tmp_path / "fig1.toml"
    f.write_text('''name = "paper_fig1"
states = ["s0", "s1", "s2"]
initial = ["s0"]
ap = ["green"]
[labels]
s0 = ["green"]
[[transitions]]
source = "s0"
target = "s1"
weight = 1
[[transitions]]
source = "s1"
target = "s2"
weight = "3/2"
[[transitions]]
source = "s1"
target = "s0"
weight = 2.0
[[transitions]]
source = "s2"
target = "s1"
weight = 0.5
''')
    w = WTS.load(f)
    assert w.labels == fig1.labels and sorted(w.weights()) == sorted(fig1.weights())
    assert BuchiWTS(w, paper_tba()).explore().states == BuchiWTS(fig1, paper_tba()).explore().states
    bad = tmp_path / "bad.toml"
    bad.write_text(f.read_text().replace('weight = "3/2"', 'weight = -1'))
    with pytest.raises(InputError, match=r"transitions\[1\]\.weight"):
        WTS.load(bad)
    bad.write_text(f.read_text().replace('target = "s2"', 'target = "s9"'))
    with pytest.raises(InputError, match=r"transitions\[1\]\.target"):
        WTS.load(bad)


@pytest.mark.parametrize("dense", [True, False])
def test_explore_arrays_matches_explore(fig1, monkeypatch, dense):
    """The vectorized exploration (dense tables, or the dict fallbacks for large code spaces)."""
    import mitlkit.systems.product.arrays as pr

    if not dense:
        monkeypatch.setattr(pr._IdMap, "DENSE", 1)
        monkeypatch.setattr(pr._StepTable, "DENSE", 1)
    for seed in range(25):
        rng = random.Random(seed)
        ts, tba = _random_wts(rng), _random_tba(rng)
        p = BuchiWTS(ts, [tba, paper_tba()] if seed % 3 == 0 else tba)
        ex = p.explore_arrays()
        g = BuchiWTS(ts, [tba, paper_tba()] if seed % 3 == 0 else tba).explore()
        assert {p.decode(c) for c in ex.codes.tolist()} == set(g.product_states)
        edges = {(p.decode(int(ex.codes[a])), p.decode(int(ex.codes[b]))) for a, b in zip(ex.src, ex.dst)}
        by_name = dict(zip(g.states, g.product_states))
        assert edges == {(by_name[e.source], by_name[e.target]) for e in g.edges}
        assert sum(ex.depth_counts) == len(ex.codes) and ex.complete
        masks = p.mask_array(ex.codes)
        assert masks.tolist() == [p.acceptance_mask(int(c)) for c in ex.codes]


@pytest.mark.parametrize("seed", range(30))
def test_fast_successor_and_mask_functions_agree(seed):
    rng = random.Random(seed)
    ts = _random_wts(rng)
    automata = [_random_tba(rng) for _ in range(1 + seed % 3)]
    p = BuchiWTS(ts, automata if len(automata) > 1 else automata[0])
    succ, mask = p.successor_function(), p.mask_function()
    seen, stack = set(p.initial_codes()), list(p.initial_codes())
    while stack:
        c = stack.pop()
        fast = succ(c)
        assert sorted(fast) == sorted(x for x, _ in p.weighted_successors(c))
        assert mask(c) == p.acceptance_mask(c)
        for t in fast:
            if t not in seen:
                seen.add(t)
                stack.append(t)


def test_graph_to_wts_keeps_the_states_with_infinite_runs():
    """The product blocks where an automaton does: those dead ends (and what only leads there) go."""
    from mitlkit.errors import InputError

    g = BuchiWTSGraph(("a", "b", "c", "d"), frozenset({"a"}),
                      (GraphEdge("a", "b", F(1)), GraphEdge("a", "c", F(1)), GraphEdge("c", "d", F(1)),
                       GraphEdge("b", "b", F(1, 2), "stay")),
                      (("b", frozenset({"p"})),), (frozenset({"b"}),), name="g")
    w = g.to_wts()
    assert w.states == ("a", "b") and w.initial == {"a"} and w.label("b") == {"p"}
    assert [(t.source, t.target, t.weight, t.action) for t in w.transitions] == [("a", "b", 1, None), ("b", "b", F(1, 2), "stay")]
    with pytest.raises(InputError, match="no infinite run"):
        BuchiWTSGraph(("a", "c"), {"a"}, (GraphEdge("a", "c", F(1)),), (), ()).to_wts()
    with pytest.raises(InputError, match="unknown state"):
        BuchiWTSGraph(("a",), {"a"}, (GraphEdge("a", "z", F(1)),), (), ())
    with pytest.raises(InputError, match="positive"):
        BuchiWTSGraph(("a",), {"a"}, (GraphEdge("a", "a", F(0)),), (), ())
