"""The paper's five-step synthesis (Sec. "Controller Synthesis"), horizon-bounded: `plan(scenario)`.

1. A TBA A_i per agent for φ_i, reading agent i's own labels L_i(l_i) (`synthesis.automata`).
2. The Büchi WTS T_i ⊗ A_i per agent, T_i restricted at step k to neighbours at cells they can
   reach by step k (`horizon.LayeredAgentTS`), explored completely within the horizon;
   the states from which an accepting lasso exists are marked. No accepting run for agent i means
   φ_i cannot be met even alone (T_i over-approximates agent i's projection of T_p), so no plan.
3. Up to R_selec selections of one accepting run per agent (the first deterministic, then random
   ones through the marked states) checked for consistency (Def. consistent_runs).
3b. (beyond the paper) From the selection with fewest invalid moves, agents with invalid moves are
   replanned one at a time against the others' fixed runs (`horizon.FixedNeighboursTS`).
4. The centralized fallback: the product WTS T_p with all agents' automata at once (generalized
   Büchi, one acceptance set per automaton, not the compiled conjunction), searched on the fly within
   the horizon, by default pruned to states where every agent can still accept (`synthesis.joint`);
   its accepting run is projected onto individual consistent runs. None: no plan.
5. Lifting to feedback laws is `Abstraction.transition_law` per step (the control module).

Every run is horizon-indexed with the horizon closure after step H (see `horizon`); the plan says
whether that loop is a real self-loop of T_p. Every timed word is re-checked against its formula
with the reference semantics before it is returned.
"""
from __future__ import annotations

import itertools
import random
import time
from collections import deque
from fractions import Fraction
from typing import Callable, Sequence

from ..abstraction.abstraction import Abstraction
from ..automata.tba import TimedBuchiAutomaton
from ..errors import ArgumentError, InternalCheckError, SearchBudgetExceeded
from ..executor import AgentExecutor
from ..graphs import accepting_components, accepting_cycle, closure, shortest_path
from ..logic.ast import Formula
from ..logic.semantics import evaluate
from ..logic.words import LassoWord
from ..progress import progress_bar
from ..scenario import Scenario
from ..systems.emptiness import build_run, search
from ..systems.product import BuchiWTS
from ..systems.run import Run, SearchStats
from .automata import agent_automaton
from .consistency import Violation, stays_put, violations
from .joint import joint_search
from .horizon import FixedNeighboursTS, HorizonTS, LayeredAgentTS, neighbour_reachable_cells
from .result import AgentPlan, Loop, Plan, Position, StepReport

DEFAULT_R_SELEC = 10


# -- Step 2: an individual Büchi WTS, explored within the horizon ----------------------------------
class IndividualProduct:
    """T_i ⊗ A_i explored completely (it is small: steps × cells × automaton states), with the
    accepting SCCs (all at step H, the only cycles) and the states that can reach them."""

    def __init__(self, ts, tba: TimedBuchiAutomaton, formula: Formula, horizon: int, max_states: int | None):
        t0 = time.perf_counter()
        self.formula = formula
        self.horizon = horizon
        self.product = p = BuchiWTS(ts, tba)
        self.initial = p.initial_codes()
        self.succ: dict[int, tuple[int, ...]] = {}
        queue = deque(self.initial)
        seen = set(self.initial)
        transitions = 0
        while queue:
            c = queue.popleft()
            out = tuple(dict.fromkeys(p.successor_codes(c)))
            self.succ[c] = out
            transitions += len(out)
            for t in out:
                if t not in seen:
                    seen.add(t)
                    if max_states is not None and len(seen) > max_states:
                        raise SearchBudgetExceeded(f"Step 2, {p.name}: more than {max_states} product states "
                                                   "(raise --max-states)", SearchStats(len(seen), transitions))
                    queue.append(t)
        self.transitions = transitions
        order = list(self.succ)
        index = {c: k for k, c in enumerate(order)}
        adj = [[index[t] for t in self.succ[c]] for c in order]
        mask = p.acceptance_mask
        self.component: dict[int, int] = {}
        self.members: list[frozenset[int]] = []
        for comp in accepting_components(adj, lambda v: mask(order[v]), p.full_mask):
            self.members.append(frozenset(order[v] for v in comp))
            for v in comp:
                self.component[order[v]] = len(self.members) - 1
        pred: dict[int, list[int]] = {}
        for c, out in self.succ.items():
            for t in out:
                pred.setdefault(t, []).append(c)
        self.good = closure(self.component, lambda c: pred.get(c, ()))  # everything that reaches an accepting SCC
        self.seconds = time.perf_counter() - t0

    @property
    def states(self) -> int:
        return len(self.succ)

    @property
    def has_run(self) -> bool:
        return any(c in self.good for c in self.initial)

    def _step(self, code: int) -> int:
        return self.product.wts_state(code)[0]

    def sample_path(self, rng: random.Random | None) -> list[int]:
        """Good states for steps 0..H: first choices if `rng` is None, else uniformly random ones."""
        choose: Callable[[list[int]], int] = (lambda xs: xs[0]) if rng is None else rng.choice
        cur = choose(sorted(c for c in self.initial if c in self.good))
        path = [cur]
        while self._step(cur) < self.horizon:
            cur = choose([t for t in self.succ[cur] if t in self.good])
            path.append(cur)
        return path

    def cells(self, path: Sequence[int]) -> list[int]:
        """The cells l_i(0..H) of a path of individual product states."""
        return [int(self.product.wts_state(c)[1]) for c in path]

    def sample(self, rng: random.Random | None) -> Run:
        """An accepting lasso through a sampled path (see `sample_path` and `complete`)."""
        return self.complete(self.sample_path(rng))

    def complete(self, path: list[int]) -> Run:
        """The accepting lasso that follows `path` (good states, steps 0..H) and then, at step H,
        the nearest accepting SCC and a cycle in it through every acceptance set."""
        cur = path[-1]
        leg = shortest_path(cur, self.component.__contains__, _steps(self.succ), self.good.__contains__, False, False)
        if leg is None:  # pragma: no cover - the analysis marked an accepting SCC reachable from here
            raise InternalCheckError("planner: no path to a state that the analysis marked reachable")
        path = path + leg[1:]
        y = path[-1]
        members = self.members[self.component[y]]
        cycle = accepting_cycle(y, members.__contains__, _steps(self.succ), self.product.acceptance_mask,
                                self.product.full_mask, False)
        stats = SearchStats(self.states, self.transitions, (), self.seconds, "explore+sample", True)
        return build_run(self.product, path[:-1], cycle, stats, formulas=[self.formula])


def _steps(succ):
    """`succ` (state -> successor states) as unit-weight successors for the emptiness path helpers."""
    return lambda c: [(t, 1) for t in succ[c]]


# -- helpers ---------------------------------------------------------------------------------------
def _cells_of(run: Run, agent: int | None, horizon: int) -> list[int]:
    """l_i(0..H) from a horizon-indexed run (states (k, cell) or (k, joint))."""
    out: list[int] = []
    for k, s in run.states:
        if k == len(out):
            out.append(int(s if agent is None else s[agent]))
    if len(out) != horizon + 1:
        raise InternalCheckError(f"planner: run covers {len(out)} steps, expected {horizon + 1}")
    return out


def _continuation_independent(formula: Formula, word: LassoWord, horizon: int, services: Sequence[str]) -> bool:
    """Whether φ holds on word[0..H] followed by every constant letter over the agent's services."""
    entries = [(word.time(k), word.letter(k)) for k in range(horizon + 1)]
    step = word.time(1) - word.time(0) if horizon else Fraction(1)
    subsets = [frozenset(c) for r in range(len(services) + 1) for c in itertools.combinations(sorted(services), r)]
    if len(subsets) > 16:
        subsets = [frozenset(), frozenset(services)]
    last = entries[-1][0]
    return all(evaluate(formula, LassoWord(tuple(entries), ((last + step, s),), step)) for s in subsets)


def _canonical_word(word: LassoWord, horizon: int, dt: Fraction) -> LassoWord:
    """The run's word with positions 0..H-1 as prefix and position H as a one-letter loop of shift δt.

    Horizon-indexed runs stay at one WTS state from step H on, so their words are equal to this
    form; the equality is checked on every position of the run's own lasso (twice round its loop).
    """
    canon = LassoWord(tuple((k * dt, word.letter(k)) for k in range(horizon)), ((horizon * dt, word.letter(horizon)),), dt)
    n = len(word.prefix) + 2 * len(word.loop)
    if any(word.letter(j) != canon.letter(j) or word.time(j) != canon.time(j) for j in range(max(n, horizon + 2))):
        raise InternalCheckError("planner: the run's word does not settle at step H")
    return canon


def _agent_plan(scenario: Scenario, i: int, run: Run, index: int, cells: list[int], auto: TimedBuchiAutomaton,
                horizon: int, joint: bool) -> AgentPlan:
    agent = scenario.agents[i]
    word = _canonical_word(run.automaton_words[index], horizon, scenario.dt)
    holds = evaluate(agent.formula, word)
    if not holds:
        raise InternalCheckError(f"planner: agent {agent.name}'s word violates {agent.formula_text}")
    positions = tuple(Position(t, int(s[i] if joint else s), run.locations[index][j], tuple(run.valuations[index][j]))
                      for j, ((_, s), t) in enumerate(zip(run.states, run.times)))
    return AgentPlan(agent.name, agent.formula_text, auto.name, tuple(cells), positions, run.loop_start,
                     word, holds, _continuation_independent(agent.formula, word, horizon, agent.services))


# -- the procedure ---------------------------------------------------------------------------------
def plan(scenario: Scenario, *, abstraction: Abstraction | None = None, max_states: int | None = None,
         progress: bool = False, seed: int = 0, replan: bool = True, decentralized: bool = True,
         reachability: bool = False, centralized: str = "pruned", executor: AgentExecutor | None = None) -> Plan:
    """Steps 1-4 for `scenario` within its horizon: a `Plan` (found or not, and why); see module doc.

    `max_states` bounds every search (SearchBudgetExceeded beyond it: no verdict); `progress` shows
    tqdm bars on stderr; `seed` fixes Step 3's random selections; `replan=False` skips Step 3b and
    `decentralized=False` goes straight to Step 4 (for comparisons); `reachability=True` also
    computes the reachable product-WTS layers (the paper's Tables 1-2; the planner does not need them);
    `centralized` picks Step 4's engine: "pruned" (`synthesis.joint`, the product searched as tuples
    of good individual states) or "product" (`BuchiWTS(T_p, [A_1..A_N])` and the emptiness search).
    `executor` (`mitlkit.executor`) runs the abstraction's per-agent tasks (default: in-process).
    """
    t0 = time.perf_counter()
    H = scenario.horizon
    ab = abstraction if abstraction is not None else Abstraction(scenario)
    reachable: tuple[tuple[int, int, int], ...] = ()
    if reachability:
        bar = _bar(progress, H, "abstraction: reachable T_p")
        reach = ab.reachable_by_step(H, progress=(lambda k: bar.update(1)) if bar else None, max_states=max_states)
        if bar:
            bar.close()
        if len(reach.steps) < H:
            raise SearchBudgetExceeded(f"abstraction: more than {max_states} reachable product-WTS states at step "
                                       f"{len(reach.steps)} (raise --max-states)", reach)
        reachable = tuple((s.step, s.states, s.cumulative) for s in reach.steps)
    bar = _bar(progress, H, "abstraction: agents' reachable cells")
    allowed, reach_cells = neighbour_reachable_cells(ab, H, progress=(lambda k: bar.update(1)) if bar else None,
                                                     executor=executor)
    if bar:
        bar.close()
    t_abs = time.perf_counter() - t0 + (ab.build_seconds if abstraction is None else 0.0)
    t1 = time.perf_counter()
    steps: list[StepReport] = []
    names = [a.name for a in scenario.agents]
    formulas = [a.formula for a in scenario.agents]

    # Step 1
    ts = time.perf_counter()
    automata = [agent_automaton(a.formula, f"A_{a.name}") for a in scenario.agents]
    steps.append(StepReport("1", "TBA per agent", seconds=time.perf_counter() - ts,
                            outcome=", ".join(f"{n}: {_count(len(t.locations), 'location')}, {_count(len(t.clocks), 'clock')}"
                                              for n, t in zip(names, automata))))
    source = (ab, tuple(automata))

    def finish(found: bool, **kw) -> Plan:
        return Plan(scenario.name, found, H, ab.dt, steps=tuple(steps), abstraction_seconds=t_abs,
                    search_seconds=time.perf_counter() - t1, reachable=reachable, source=source, **kw)

    def assemble(producer: str, runs: list[tuple[Run, int]], cells: list[list[int]], joint: bool) -> Plan:
        agents = tuple(_agent_plan(scenario, i, run, idx, cells[i], automata[i], H, joint)
                       for i, (run, idx) in enumerate(runs))
        final = [cells[i][H] for i in range(ab.N)]
        return finish(True, agents=agents, produced_by=producer,
                      loop=Loop("wts-self-loop" if stays_put(ab, final) else "horizon-closure", H, 1))

    # Step 2
    ts = time.perf_counter()
    individual = [IndividualProduct(LayeredAgentTS(ab, i, allowed[i], H), automata[i], formulas[i], H, max_states)
                  for i in range(ab.N)]
    alone = [names[i] for i, ind in enumerate(individual) if not ind.has_run]
    steps.append(StepReport("2", "Büchi WTS T_i ⊗ A_i per agent", sum(x.states for x in individual),
                            sum(x.transitions for x in individual), time.perf_counter() - ts,
                            "accepting runs for every agent" if not alone else f"no accepting run for {', '.join(alone)}",
                            {"states_per_agent": {n: x.states for n, x in zip(names, individual)}}))
    if alone:
        def stuck(i: int) -> str:
            k = next((k for k in range(1, H + 1) if not reach_cells[k][i]), None)
            return "" if k is None else (f" (the abstraction gives it no transition at step {k - 1}; "
                                         f"well_posedness = {ab.well_posedness!r})")

        reason = "; ".join(f"agent {n}'s formula {scenario.agents[names.index(n)].formula_text} cannot be met "
                           f"even alone within the horizon of {H} steps{stuck(names.index(n))}" for n in alone)
        return finish(False, reason=reason, unmet_alone=tuple(alone))

    best: tuple[list[Violation], list[list[int]], list[list[int]]] | None = None  # (invalid moves, cells, paths)
    if decentralized:
        # Step 3
        ts = time.perf_counter()
        R = scenario.R_selec or DEFAULT_R_SELEC
        rng = random.Random(seed)
        tried: set[tuple] = set()
        attempts = 0
        for r in range(R):
            for _ in range(20):  # look for a selection not tried yet
                paths = [ind.sample_path(None if r == 0 else rng) for ind in individual]
                cells = [ind.cells(path) for ind, path in zip(individual, paths)]
                key = tuple(map(tuple, cells))
                if key not in tried or r == 0:
                    break
            if key in tried:
                break
            tried.add(key)
            attempts += 1
            bad = violations(ab, cells, H)
            if best is None or len(bad) < len(best[0]):
                best = (bad, cells, paths)
            if not bad:
                break
        found = best is not None and not best[0]
        steps.append(StepReport("3", "selection of individual accepting runs", seconds=time.perf_counter() - ts,
                                outcome=(f"consistent selection at attempt {attempts}" if found else
                                         f"{attempts} selections (R_selec = {R}), none consistent; best has "
                                         f"{len(best[0])} invalid moves"),
                                detail={"attempts": attempts, "R_selec": R}))
        if found:
            runs = [ind.complete(path) for ind, path in zip(individual, best[2])]
            return assemble("selection", [(run, 0) for run in runs], best[1], False)

        # Step 3b
        if replan and best is not None:
            ts = time.perf_counter()
            bad, cells = best[0], [list(c) for c in best[1]]
            runs: list[Run | None] = [None] * ab.N  # replanned agents' runs; the others complete their path
            nstates = ntrans = replans = 0
            while bad:
                progressed = False
                order = sorted({v.agent for v in bad}, key=lambda a: -sum(v.agent == a for v in bad))
                for i in order:
                    if not any(v.agent == i for v in violations(ab, cells, H)):
                        continue
                    product = BuchiWTS(FixedNeighboursTS(ab, i, cells, H), automata[i])
                    found = search(product, strategy="first", max_states=max_states, formulas=[formulas[i]])
                    run = found.run
                    nstates += found.stats.states
                    ntrans += found.stats.transitions
                    replans += 1
                    if run is not None:
                        cells[i] = _cells_of(run, None, H)
                        runs[i] = run
                        progressed = True
                new_bad = violations(ab, cells, H)
                if not progressed or len(new_bad) >= len(bad):
                    bad = new_bad
                    break
                bad = new_bad
            steps.append(StepReport("3b", "replanning against neighbours' runs", nstates, ntrans,
                                    time.perf_counter() - ts,
                                    "consistent" if not bad else f"{len(bad)} invalid moves remain",
                                    {"replans": replans}))
            if not bad:
                done = [run if run is not None else ind.complete(path) for run, ind, path in zip(runs, individual, best[2])]
                return assemble("replanning", [(run, 0) for run in done], cells, False)

    # Step 4
    ts = time.perf_counter()
    title = "centralized product Büchi WTS T_p ⊗ A_1 ⊗ … ⊗ A_N"
    if centralized == "pruned":
        paths, nstates, ntrans, _ = joint_search(ab, individual, H, max_states, progress)
        runs = None if paths is None else [ind.complete(path) for ind, path in zip(individual, paths)]
        steps.append(StepReport("4", title + " (pruned by Step 2)", nstates, ntrans, time.perf_counter() - ts,
                                "accepting run found" if runs else "no accepting run within the horizon",
                                {"engine": "pruned"}))
    elif centralized == "product":
        product = BuchiWTS(HorizonTS(ab.product_wts(), H, ab.dt, "T_p"), list(automata),
                           [(lambda st, i=i: ab.label(i, st[1][i])) for i in range(ab.N)],
                           name="T_p⊗" + "⊗".join(t.name for t in automata))
        found = search(product, strategy="first", max_states=max_states, progress=progress, formulas=formulas)
        run = found.run
        runs = None if run is None else [run] * ab.N
        steps.append(StepReport("4", title, found.stats.states, found.stats.transitions, time.perf_counter() - ts,
                                "accepting run found" if run is not None else "no accepting run within the horizon",
                                {"engine": "product"}))
    else:
        raise ArgumentError("centralized", f"unknown engine {centralized!r} (pruned | product)")
    if runs is None:
        return finish(False, reason=(f"every agent's formula can be met alone, but not all together: the product "
                                     f"WTS has no run meeting {' and '.join(a.formula_text for a in scenario.agents)} "
                                     f"within the horizon of {H} steps"))
    joint = centralized == "product"
    cells = [_cells_of(run, i if joint else None, H) for i, run in enumerate(runs)]
    if violations(ab, cells, H):
        raise InternalCheckError("planner: the projected product run is not consistent")
    return assemble("centralized", [(run, i if joint else 0) for i, run in enumerate(runs)], cells, joint)


def _bar(progress: bool, total: int, desc: str):
    return progress_bar(desc, total=total, unit="step") if progress else None


def _count(k: int, noun: str) -> str:
    return f"{k} {noun}" + ("" if k == 1 else "s")
