"""Discrete-clock generalized-Büchi emptiness: paper examples, brute-force cross-checks, strategies,
horizons, budgets, the re-check, and the "any subset of L(s)" option."""
from __future__ import annotations

import itertools
import random
from fractions import Fraction as F

import networkx as nx
import pytest

from mitlkit.automata.tba import ClockConstraint as CC, Edge, TimedBuchiAutomaton as TBA
from mitlkit.errors import InternalCheckError, InputError, SearchBudgetExceeded
from mitlkit.logic.ast import Always, And, Atom, Eventually, Interval, Not
from mitlkit.logic.parser import parse
from mitlkit.logic.semantics import evaluate
from mitlkit.logic.words import LassoWord
from mitlkit.systems.emptiness import find_run, search
from mitlkit.systems.product import BuchiWTS
from mitlkit.systems.run import Run
from mitlkit.systems.wts import WTS, Transition
from tests.support.paths import WTS_EXAMPLE

EXAMPLE = WTS_EXAMPLE


# -- hand-made TBAs for position-0 obligations F_I l and G_I l (l a literal) ------------------------
def _lit(p: str, neg: bool) -> dict:
    return {"negative": {p}} if neg else {"positive": {p}}


def _in(i: Interval) -> tuple[CC, ...]:
    cs = [CC("c", ">=" if i.lo_closed else ">", i.lo)]
    if i.hi is not None:
        cs.append(CC("c", "<=" if i.hi_closed else "<", i.hi))
    return tuple(cs)


def tba_eventually(i: Interval, p: str, neg: bool = False) -> TBA:
    edges = [Edge("w", "w"), Edge("w", "d", constraints=_in(i), resets={"c"}, **_lit(p, neg)), Edge("d", "d", resets={"c"})]
    return TBA(("w", "d"), {"w"}, ("c",), tuple(edges), ap={p}, acceptance=({"d"},), name=f"F{i}{p}")


def tba_always(i: Interval, p: str, neg: bool = False) -> TBA:
    edges = [Edge("w", "w", constraints=_in(i), **_lit(p, neg)), Edge("d", "d", resets={"c"})]
    if i.lo > 0 or not i.lo_closed:
        edges.append(Edge("w", "w", constraints=(CC("c", "<" if i.lo_closed else "<=", i.lo),)))
    if i.hi is not None:
        edges.append(Edge("w", "d", constraints=(CC("c", ">" if i.hi_closed else ">=", i.hi),), resets={"c"}))
    return TBA(("w", "d"), {"w"}, ("c",), tuple(edges), ap={p}, acceptance=(), name=f"G{i}{p}")


def tba_infinitely_often(p: str) -> TBA:
    """GF p (a Büchi condition, no clocks)."""
    edges = (Edge("n", "y", positive={p}), Edge("y", "y", positive={p}), Edge("n", "n", negative={p}), Edge("y", "n", negative={p}))
    return TBA(("n", "y"), {"n"}, (), edges, ap={p}, acceptance=({"y"},), name=f"GF{p}")


@pytest.fixture(scope="module")
def fig1() -> WTS:
    return WTS.load(EXAMPLE)


F25 = parse("F[2,5] green")
G05 = parse("G[0,5] green")


# -- the paper's example (Fig. 1) ------------------------------------------------------------------
@pytest.mark.parametrize("strategy", ["first", "fewest_steps", "least_time"])
def test_paper_eventually_has_a_run(fig1, strategy):
    r = find_run(fig1, tba_eventually(Interval(2, 5, True, True), "green"), strategy=strategy)
    assert isinstance(r, Run)
    assert evaluate(F25, r.word)
    assert r.times[0] == 0 and r.states[0] == "s0"
    assert r.word.shift == r.period > 0
    assert len(r.states) == len(r.times) == len(r.actions) == len(r.prefix) + len(r.cycle)
    for (s, t), (s2, t2) in zip(r.timed_run(), r.timed_run()[1:]):
        assert any(tt == s2 and t + w == t2 for _, tt, w in fig1.successors(s))
    # the cycle closes: last state steps back to the loop start within one period
    last, first = r.states[-1], r.states[r.loop_start]
    assert any(tt == first and r.times[-1] + w == r.times[r.loop_start] + r.period for _, tt, w in fig1.successors(last))
    assert r.stats.states > 0 and r.stats.transitions > 0 and sum(r.stats.depth_counts) == r.stats.states


def test_paper_always_has_no_run(fig1):
    assert find_run(fig1, tba_always(Interval(0, 5, True, True), "green")) is None
    r = find_run(fig1, tba_always(Interval(0, 1, True, False), "green"))  # only s0 at time 0 counts
    assert r is not None and evaluate(parse("G[0,1) green"), r.word)


def _restricted(fig1: WTS, path: list[str], weights: list[F]) -> WTS:
    """The paper's run as a WTS of its own: position j is state s<j>, labelled like the paper's state."""
    names = [f"{s}@{j}" for j, s in enumerate(path)]
    trans = [Transition(names[j], names[(j + 1) % len(names)], weights[j]) for j in range(len(names))]
    return WTS(tuple(names), frozenset({names[0]}), fig1.ap, tuple((n, fig1.label(s)) for n, s in zip(names, path)), tuple(trans))


def test_paper_runs_r1_r2(fig1):
    r1 = _restricted(fig1, ["s0", "s1"], [F(1), F(2)])  # (s0,0)(s1,1)(s0,3)(s1,4)(s0,6)...
    r2 = _restricted(fig1, ["s0", "s1", "s2", "s1"], [F(1), F(3, 2), F(1, 2), F(2)])  # (s0,0)(s1,1)(s2,2.5)(s1,3)(s0,5)...
    f25, g05 = tba_eventually(Interval(2, 5, True, True), "green"), tba_always(Interval(0, 5, True, True), "green")
    run1 = find_run(r1, f25)
    assert run1 is not None and [s.split("@")[0] for s in run1.states[:3]] == ["s0", "s1", "s0"]
    assert run1.times[:3] == (0, 1, 3)
    assert find_run(r2, g05) is None  # r2 ⊭ G[0,5] green (green only at time 0)
    assert find_run(r1, g05) is None
    run2 = find_run(r2, f25)  # s0 again at time 5 ∈ [2,5]
    assert run2 is not None and evaluate(F25, run2.word)
    assert F(5) in run2.word.entries(8)[4]


# -- cross-check against brute-force enumeration of runs ---------------------------------------------
def _random_wts(rng: random.Random) -> WTS:
    n = rng.randint(1, 4)
    states = [f"s{i}" for i in range(n)]
    trans = [Transition(s, t, F(rng.randint(1, 3))) for s in states for t in rng.sample(states, rng.randint(1, min(n, 3)))]
    if rng.random() < 0.4:  # a parallel transition with another weight (repeated product edges)
        t = rng.choice(trans)
        trans.append(Transition(t.source, t.target, t.weight + 1, "slow"))
    labels = [(s, frozenset(p for p in ("p", "q") if rng.random() < 0.5)) for s in states]
    return WTS(tuple(states), frozenset({"s0"}), frozenset({"p", "q"}), tuple(labels), tuple(trans))


def _random_obligation(rng: random.Random):
    lo = rng.randint(0, 2)
    i = Interval(lo, rng.randint(lo + 1, 4), rng.random() < 0.5, rng.random() < 0.5)
    p, neg = rng.choice("pq"), rng.random() < 0.3
    lit = Not(Atom(p)) if neg else Atom(p)
    if rng.random() < 0.5:
        return Eventually(lit, i), tba_eventually(i, p, neg)
    return Always(lit, i), tba_always(i, p, neg)


def _lasso_of(ts: WTS, path: list[str], weights: list[F]) -> LassoWord:
    """The lasso word of `path` continued by always taking the first transition until a state repeats."""
    states, ws = list(path), list(weights)
    first_seen = {}
    j = len(states) - 1
    while states[j] not in first_seen:
        first_seen[states[j]] = j
        _, t, w = ts.successors(states[j])[0]
        states.append(t)
        ws.append(w)
        j += 1
    loop = first_seen[states[j]]
    times = [F(0)]
    for w in ws[:j]:
        times.append(times[-1] + w)
    entries = [(t, ts.label(s)) for t, s in zip(times, states)]
    return LassoWord(tuple(entries[:loop]), tuple(entries[loop:j]), times[j] - times[loop])


def _brute_force(ts: WTS, formula, horizon: F) -> bool:
    """Whether some run satisfies a formula decided by the positions up to `horizon` (and one more)."""
    stack = [([s], [], F(0)) for s in ts.initial_states()]
    while stack:
        path, ws, t = stack.pop()
        if t > horizon:
            if evaluate(formula, _lasso_of(ts, path, ws)):
                return True
            continue
        for _, s2, w in ts.successors(path[-1]):
            stack.append((path + [s2], ws + [w], t + w))
    return False


@pytest.mark.parametrize("seed", range(40))
def test_single_obligation_matches_brute_force(seed):
    rng = random.Random(seed)
    ts = _random_wts(rng)
    f, tba = _random_obligation(rng)
    run = find_run(ts, tba, strategy=rng.choice(["first", "fewest_steps", "least_time"]), engine=rng.choice(["dfs", "batch"]))
    assert (run is not None) == _brute_force(ts, f, f.interval.hi)
    if run is not None:
        assert evaluate(f, run.word)


@pytest.mark.parametrize("seed", range(40, 70))
def test_two_automata_match_brute_force_of_the_conjunction(seed):
    rng = random.Random(seed)
    ts = _random_wts(rng)
    (f1, a1), (f2, a2) = _random_obligation(rng), _random_obligation(rng)
    product = BuchiWTS(ts, [a1, a2])
    run = search(product, formulas=[f1, f2], engine="batch" if seed % 2 else "dfs").run
    assert (run is not None) == _brute_force(ts, And(f1, f2), max(f1.interval.hi, f2.interval.hi))
    if run is not None:
        assert len(run.locations) == 2 and evaluate(And(f1, f2), run.word)


# -- generalized Büchi --------------------------------------------------------------------------------
def _two_loops() -> WTS:
    """From hub h: a loop through a (label a) and a loop through b (label b); c is a trap labelled a."""
    trans = [Transition("h", "a", 1), Transition("a", "h", 1), Transition("h", "b", 2), Transition("b", "h", 1),
             Transition("h", "c", 1), Transition("c", "c", 1)]
    labels = (("h", frozenset()), ("a", frozenset({"a"})), ("b", frozenset({"b"})), ("c", frozenset({"a"})))
    return WTS(("h", "a", "b", "c"), frozenset({"h"}), frozenset({"a", "b"}), labels, tuple(trans))


@pytest.mark.parametrize("engine", ["dfs", "batch"])
def test_generalized_buchi_visits_every_acceptance_set(engine):
    ts = _two_loops()
    for strategy in ("first", "fewest_steps", "least_time"):
        run = find_run(ts, [tba_infinitely_often("a"), tba_infinitely_often("b")], strategy=strategy, engine=engine)
        assert run is not None
        loop = set(run.states[run.loop_start:])
        assert {"a", "b"} <= loop and "c" not in loop
        assert set(run.locations[0][run.loop_start:]) >= {"y"} and set(run.locations[1][run.loop_start:]) >= {"y"}
    # without the b-loop, GF a ∧ GF b is empty although GF a alone is not
    no_b = WTS(ts.states, ts.initial, ts.ap, ts.labels, tuple(t for t in ts.transitions if t.target != "b"))
    assert find_run(no_b, [tba_infinitely_often("a"), tba_infinitely_often("b")], engine=engine) is None
    assert find_run(no_b, tba_infinitely_often("a"), engine=engine) is not None


def _optimum(product: BuchiWTS, weighted: bool):
    """Independent optimum via networkx on the explicit graph: distance to the nearest accepting-SCC state."""
    g = product.explore()
    dg = nx.DiGraph()
    dg.add_nodes_from(g.states)
    for e in g.edges:
        w = e.weight if weighted else 1
        if not dg.has_edge(e.source, e.target) or dg[e.source][e.target]["w"] > w:
            dg.add_edge(e.source, e.target, w=w)
    good = set()
    for comp in nx.strongly_connected_components(dg):
        cyclic = len(comp) > 1 or any(dg.has_edge(s, s) for s in comp)
        if cyclic and all(comp & acc for acc in g.acceptance):
            good |= comp
    if not good:
        return None
    best = None
    for s0 in g.initial:
        dist = nx.single_source_dijkstra_path_length(dg, s0, weight="w")
        for s in good & set(dist):
            best = dist[s] if best is None else min(best, dist[s])
    return best


@pytest.mark.parametrize("engine", ["dfs", "batch"])
@pytest.mark.parametrize("seed", range(20))
def test_fewest_steps_and_least_time_prefixes_are_optimal(seed, engine):
    rng = random.Random(seed)
    ts = _random_wts(rng)
    automata = [tba_infinitely_often(rng.choice("pq")), _random_obligation(rng)[1]]
    product = BuchiWTS(ts, automata)
    steps, time_ = _optimum(product, False), _optimum(product, True)
    r1 = search(BuchiWTS(ts, automata), strategy="fewest_steps", engine=engine).run
    r2 = search(BuchiWTS(ts, automata), strategy="least_time", engine=engine).run
    assert (r1 is None) == (steps is None) == (r2 is None)
    if r1 is not None:
        assert len(r1.prefix) == steps
        assert r2.times[r2.loop_start] == time_


# -- horizons, budgets, statistics ----------------------------------------------------------------------
def test_horizons_restrict_the_search(fig1):
    f = tba_eventually(Interval(2, 5, True, True), "green")
    # the first green in [2,5] is s0 at time 3 (position 2); the accepting loop needs more states
    assert find_run(fig1, f, horizon_steps=1) is None
    assert find_run(fig1, f, horizon_steps=20) is not None
    assert find_run(fig1, f, horizon_time=2) is None
    assert find_run(fig1, f, horizon_time=30) is not None
    with pytest.raises(InputError, match="not both"):
        find_run(fig1, f, horizon_time=3, horizon_steps=3)
    verdicts = {engine: [find_run(fig1, f, strategy="fewest_steps", horizon_steps=k, engine=engine) is not None
                         for k in range(12)] for engine in ("dfs", "batch")}
    assert verdicts["dfs"] == verdicts["batch"] and verdicts["dfs"][0] is False and verdicts["dfs"][-1] is True


@pytest.mark.parametrize("seed", range(10))
def test_engines_agree_on_explored_states(seed):
    rng = random.Random(seed)
    ts = _random_wts(rng)
    automata = [_random_obligation(rng)[1], tba_infinitely_often("p")]
    runs = [search(BuchiWTS(ts, automata), strategy="fewest_steps", engine=e).run for e in ("dfs", "batch")]
    assert (runs[0] is None) == (runs[1] is None)
    if runs[0] is not None:
        assert runs[0].stats.states == runs[1].stats.states == len(BuchiWTS(ts, automata).explore().states)
        assert len(runs[0].prefix) == len(runs[1].prefix)


def test_budget_exhaustion_reports_stats(fig1):
    g = tba_always(Interval(0, 5, True, True), "green")
    with pytest.raises(SearchBudgetExceeded, match="budget of 3 product states") as e:
        find_run(fig1, tba_eventually(Interval(2, 5, True, True), "green"), max_states=3)
    assert e.value.stats.states == 3 and not e.value.stats.complete
    assert find_run(fig1, g, max_states=1000) is None
    with pytest.raises(SearchBudgetExceeded):
        find_run(fig1, tba_eventually(Interval(2, 5, True, True), "green"), strategy="least_time", max_states=5)
    with pytest.raises(InputError, match="max_states"):
        find_run(fig1, g, max_states=0)


def test_statistics_of_an_empty_search_and_progress(fig1, capsys):
    product = BuchiWTS(fig1, tba_always(Interval(0, 5, True, True), "green"))
    for engine in ("dfs", "batch"):
        found = search(product, strategy="fewest_steps", engine=engine, progress=True)
        st = found.stats
        assert found.run is None
        assert st.complete and st.states >= 1 and sum(st.depth_counts) == st.states
    assert "states" in capsys.readouterr().err  # the tqdm bar went to stderr


def test_search_statistics_per_depth(fig1):
    run = find_run(fig1, tba_eventually(Interval(2, 5, True, True), "green"), strategy="fewest_steps")
    st = run.stats
    assert st.complete and st.strategy == "fewest_steps"
    assert st.states == len(BuchiWTS(fig1, tba_eventually(Interval(2, 5, True, True), "green")).explore().states)
    assert sum(st.depth_counts) == st.states and st.depth_counts[0] >= 1
    assert st.seconds >= 0 and "states" in str(st)


# -- the re-check --------------------------------------------------------------------------------------
def test_a_witness_violating_the_given_formula_is_an_internal_error(fig1):
    product = BuchiWTS(fig1, tba_eventually(Interval(2, 5, True, True), "green"))
    with pytest.raises(InternalCheckError, match="violates"):
        search(product, formulas=[G05])
    assert search(product, formulas=[F25]).run is not None


def test_a_wrong_product_table_is_caught(fig1):
    """Corrupt the product's step table: the exact replay against the TBA must notice."""
    product = BuchiWTS(fig1, tba_eventually(Interval(2, 5, True, True), "green"))
    aut = product.automata[0]
    real = aut.step

    def bad(a, lid, w):  # a bogus jump into the accepting location "d" with the clock at 0
        return tuple(sorted(set(real(a, lid, w)) | {aut.loc_index["d"] * aut.nv}))

    aut.step = bad
    with pytest.raises(InternalCheckError, match="no edge into d"):
        search(product)
    assert search(product, check=False).run is not None


# -- services: any subset of L(s) ----------------------------------------------------------------------
def test_subset_letters(fig1):
    never_green = tba_always(Interval(0, 3, True, True), "green", neg=True)  # G[0,3] !green
    assert find_run(fig1, never_green) is None  # s0 (time 0) is green
    run = find_run(fig1, never_green, subset_letters=True)
    assert run is not None
    (w,) = run.automaton_words
    assert all(w.letter(j) <= run.word.letter(j) for j in range(len(run.states)))
    assert evaluate(parse("G[0,3] !green"), w) and not evaluate(parse("G[0,3] !green"), run.word)
    ev = find_run(fig1, tba_eventually(Interval(2, 5, True, True), "green"), subset_letters=True)
    assert ev is not None and evaluate(F25, ev.automaton_words[0])
    assert any("green" in ev.automaton_words[0].letter(j) for j in range(len(ev.states)))


def test_subset_letters_per_automaton():
    ts = _two_loops()
    both = [tba_always(Interval(0, 2, True, True), "a", neg=True), tba_infinitely_often("a")]
    # agent 1 may withhold service a; agent 2 reads the labels as they are
    run = find_run(ts, both, subset_letters=[True, False])
    assert run is not None
    assert run.automaton_words[1].letter(1) == run.word.letter(1)
    assert find_run(ts, both, subset_letters=[False, False]) is not None  # h at 0, a at 1 ∈ [0,2]? a is reached at 1
    strict = [tba_always(Interval(0, 2, True, True), "h_never", neg=True), tba_infinitely_often("a")]
    assert find_run(ts, strict) is not None


def test_bad_options(fig1):
    f = tba_eventually(Interval(2, 5, True, True), "green")
    with pytest.raises(InputError, match="strategy"):
        find_run(fig1, f, strategy="fastest")
    with pytest.raises(InputError, match="formula"):
        find_run(fig1, 42)
    with pytest.raises(InputError, match="subset_letters"):
        find_run(fig1, [f, f], subset_letters=[True])


def test_implicit_grid_with_projection_of_a_joint_state():
    """A two-agent joint state; the automaton reads agent 1's cell label only (the planner's use)."""
    class Joint:
        def initial_states(self):
            return [(0, 0)]

        def label(self, s):
            return frozenset({f"a{s[0]}", f"b{s[1]}"})

        def successors(self, s):
            return [(f"{i}{j}", ((s[0] + i) % 4, (s[1] + j) % 3), F(1)) for i, j in itertools.product((0, 1), repeat=2)]

    tba = tba_eventually(Interval(3, 4, True, True), "a3")
    run = find_run(Joint(), tba, projections=[lambda s: {f"a{s[0]}"}], strategy="least_time")
    assert run is not None and run.times[run.loop_start] == 3
    assert run.automaton_words[0].letter(3) == {"a3"}
    assert find_run(Joint(), tba_eventually(Interval(0, 2, True, True), "a3"), projections=[lambda s: {f"a{s[0]}"}]) is None


# -- with the MITL compiler: formulas as text and random bounded formulas ----------------------------
def test_find_run_compiles_formula_text(fig1):
    run = find_run(fig1, "F[2,5] green")
    assert run is not None and evaluate(F25, run.word)
    assert find_run(fig1, "G[0,5] green") is None
    assert find_run(fig1, G05) is None
    both = find_run(fig1, ["F[2,5] green", "G[0,1) green"], strategy="least_time")
    assert both is not None and evaluate(And(F25, parse("G[0,1) green")), both.word)


def _horizon_of(f) -> F | None:
    """The time up to which positions decide `f` at 0 (None if an interval is unbounded)."""
    from mitlkit.logic.ast import Temporal

    kids = [_horizon_of(c) for c in f.children()]
    if any(k is None for k in kids):
        return None
    h = max(kids, default=F(0))
    if isinstance(f, Temporal):
        if f.interval.hi is None:
            return None
        h += f.interval.hi
    return h


@pytest.mark.parametrize("seed", range(30))
def test_compiled_bounded_formulas_match_brute_force(seed):
    from tests.support.generate import random_formula

    rng = random.Random(1000 + seed)
    while True:
        f = random_formula(rng, ("p", "q"), rng.randint(1, 2), ends=(F(0), F(1, 2), F(1), F(3, 2), F(2)))
        h = _horizon_of(f)
        if h is not None and h <= 4:
            break
    ts = _random_wts(rng)
    run = find_run(ts, f, strategy=rng.choice(["first", "fewest_steps", "least_time"]))
    assert (run is not None) == _brute_force(ts, f, h), str(f)
    if run is not None:
        assert evaluate(f, run.word)


def test_hybrid_engine_switches_to_batch(fig1, monkeypatch):
    import mitlkit.systems.emptiness.dispatch as em

    f = tba_eventually(Interval(2, 5, True, True), "green")
    monkeypatch.setattr(em, "HYBRID_DFS_STATES", 3)
    run = find_run(fig1, f, engine="hybrid")
    assert run is not None and run.stats.complete  # the batch engine finished the job
    assert find_run(fig1, tba_always(Interval(0, 5, True, True), "green"), engine="hybrid") is None
    with pytest.raises(SearchBudgetExceeded):
        find_run(fig1, f, engine="hybrid", max_states=3)
    monkeypatch.setattr(em, "HYBRID_DFS_STATES", 1000)
    run = find_run(fig1, f, engine="hybrid")
    assert run is not None and not run.stats.complete  # found on the fly


@pytest.mark.slow
def test_auto_engine_avoids_batch_when_codes_would_overflow(fig1):
    """Many automata: product codes beyond 64 bits; auto falls back to the dfs engine (Python ints)."""
    automata = [tba_eventually(Interval(2, 5 + k, True, True), "green") for k in range(12)]
    product = BuchiWTS(fig1, automata)
    assert not product.batch_ok()
    run = search(product, strategy="fewest_steps").run
    assert run is not None and len(run.locations) == 12
    with pytest.raises(InputError, match="64 bits"):
        search(BuchiWTS(fig1, automata), strategy="fewest_steps", engine="batch")


# -- budgets: every exploration stops on max_states and on the memory budget, with its statistics --------
class _Line:
    """An implicit WTS 0 -> 1 -> 2 -> ... (never `goal`): every exploration of it is cut by a budget."""

    name = "line"

    def initial_states(self):
        return [0]

    def label(self, s):
        return frozenset()

    def successors(self, s):
        return [(None, s + 1, 1)]


def _explorations(memory, max_states: int) -> dict:
    """Each exploration of the systems package on `_Line` (which only budgets can stop)."""
    from mitlkit.systems.emptiness import reachable_states

    never = tba_infinitely_often("goal")
    budgets = dict(memory=memory, max_states=max_states)
    return {
        "dfs": lambda: search(BuchiWTS(_Line(), never), **budgets),
        "batch": lambda: search(BuchiWTS(_Line(), never), engine="batch", strategy="fewest_steps", **budgets),
        "horizon": lambda: search(BuchiWTS(_Line(), never), horizon_steps=10**7, **budgets),
        "explore": lambda: BuchiWTS(_Line(), never).explore(**budgets),
        "reachable": lambda: reachable_states(BuchiWTS(_Line(), never), **budgets),
    }


@pytest.mark.parametrize("which", ["dfs", "batch", "horizon", "explore", "reachable"])
def test_every_exploration_stops_at_the_memory_budget_with_statistics(which):
    from mitlkit.budget import MemoryBudget
    from mitlkit.errors import MemoryBudgetExceeded
    from mitlkit.systems.run import SearchStats

    tiny = MemoryBudget(1)  # any process is above one byte: the first check stops
    with pytest.raises(MemoryBudgetExceeded) as e:
        _explorations(tiny, 10**7)[which]()
    stats = e.value.stats
    states = stats.states if isinstance(stats, SearchStats) else stats["states"]
    assert 0 < states <= 10**4 and e.value.limit == 1 and "memory budget" in str(e.value)
    if isinstance(stats, SearchStats):
        assert not stats.complete


@pytest.mark.parametrize("which", ["dfs", "batch", "horizon", "explore", "reachable"])
def test_every_exploration_stops_at_the_state_budget_with_statistics(which):
    from mitlkit.systems.run import SearchStats

    with pytest.raises(SearchBudgetExceeded) as e:
        _explorations(None, 500)[which]()
    stats = e.value.stats
    states = stats.states if isinstance(stats, SearchStats) else stats["states"]
    assert states == 500 and e.value.limit == 500
