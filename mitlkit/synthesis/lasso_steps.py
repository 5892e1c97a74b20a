"""Lasso plans over the time-invariant product WTS T_p, Steps 2–4, one function per step (`plan_lasso`).

Step 2 computes the reachable cover R_i (`cover.reachable_cover`) and explores each agent's cover
Büchi WTS `CoverAgentTS ⊗ A_i` completely, marking its good states. Step 3 selects individual
accepting lassos and unifies them into a joint lasso (`lasso.select`); Step 3b plans agents
against the others' fixed lasso, first agent by agent (`lasso.replan_in_turn`), then from Step 3's
best joint lasso (`lasso.replan`); Step 4 searches the joint product on the fly, pruned to good
parts (`lasso_joint.joint_search`), and is complete. The first step yielding a joint lasso whose
cells are a run of T_p forever (prefix, cycle and wrap-around) makes the plan.

With a bound K (`--horizon K`) everything is restricted to configurations within K − 1 steps of the
initial one, which holds every lasso with prefix + cycle ≤ K positions: a "no plan" is then
bounded; without it, it is exact.
"""
from __future__ import annotations

import time
from typing import Sequence

from ..errors import BudgetExceeded, InternalCheckError
from ..logic.semantics import evaluate
from .consistency import describe_conflicts, lasso_violations
from .cover import CoverAgentTS, ReachableCover, reachable_cover
from .individual import IndividualProduct
from .lasso import AgentLasso, joint_cells, replan as replan_lassos, replan_in_turn, select
from .lasso_joint import joint_search
from .planner import Planning
from .result import AgentPlan, Loop, Plan, Position, StepReport


def plan_lasso(ctx: Planning, K: int | None, *, replan: bool, decentralized: bool) -> Plan:
    """Steps 2–4 of the lasso search; `K` bounds prefix + cycle (None: complete)."""
    cover, individual, alone = step2(ctx, K)
    if alone:
        return _no_plan_alone(ctx, K, cover, alone)
    if ctx.stops_after("2"):
        return ctx.stopped("2", "lasso", K)
    if decentralized:
        best = step3(ctx, individual, K)
        if best is not None and not best[0]:
            return assemble(ctx, K, "selection", best[1])
        if ctx.stops_after("3"):
            return ctx.stopped("3", "lasso", K)
        if replan:
            lassos = step3b(ctx, best, K)
            if lassos is not None:
                return assemble(ctx, K, "replanning", lassos)
        if ctx.stops_after("3b"):
            return ctx.stopped("3b", "lasso", K)
    try:
        lassos = step4(ctx, individual, K)
    except BudgetExceeded as e:
        raise ctx.centralized_budget(e) from None
    if lassos is None:
        within = "" if K is None else f" with prefix + cycle ≤ {K} steps (bounded by --horizon; raise it or drop it)"
        return ctx.finish(False, "lasso", K, reason=(
            "every agent's formula can be met alone, but not all together: the product WTS T_p ⊗ A_1 ⊗ … ⊗ A_N has "
            f"no accepting lasso{within} meeting {' and '.join(a.formula_text for a in ctx.scenario.agents)}"))
    return assemble(ctx, K, "centralized", lassos)


# -- Step 2 ---------------------------------------------------------------------------------------------
def step2(ctx: Planning, K: int | None) -> tuple[ReachableCover, list[IndividualProduct], list[str]]:
    """The reachable cover and each agent's cover Büchi WTS with its good states; (cover, products,
    agents without an accepting lasso)."""
    ts = time.perf_counter()
    ab = ctx.ab
    cover = reachable_cover(ab, None if K is None else K - 1)
    individual = [IndividualProduct(CoverAgentTS(ab, i, cover), ctx.automata[i], a.formula, max_states=ctx.max_states)
                  for i, a in enumerate(ctx.scenario.agents)]
    alone = [n for n, ind in zip(ctx.names, individual) if not ind.has_run]
    ctx.report(StepReport(
        "2", "Büchi WTS T_i ⊗ A_i per agent over its reachable cells", sum(x.states for x in individual),
        sum(x.transitions for x in individual), time.perf_counter() - ts,
        "accepting lassos for every agent" if not alone else f"no accepting lasso for {', '.join(alone)}",
        {"states_per_agent": {n: x.states for n, x in zip(ctx.names, individual)},
         "reachable_cells": dict(zip(ctx.names, cover.sizes)), "cover_steps": cover.rounds,
         "cover_seconds": round(cover.seconds, 6), "cover_bounded": cover.bounded}))
    return cover, individual, alone


def _no_plan_alone(ctx: Planning, K: int | None, cover: ReachableCover, alone: list[str]) -> Plan:
    names = ctx.names
    where = ("within the cells it can reach in " + f"{K - 1} steps" if cover.bounded else
             "on the cells it can ever reach, with its neighbours anywhere they can ever be")
    reason = "; ".join(f"agent {n}'s formula {ctx.scenario.agents[names.index(n)].formula_text} cannot be met even "
                       f"alone: no infinite run of its WTS {where} satisfies it"
                       + (" (bounded by --horizon)" if cover.bounded else "") for n in alone)
    return ctx.finish(False, "lasso", K, reason=reason, unmet_alone=tuple(alone))


# -- Step 3 ---------------------------------------------------------------------------------------------
def step3(ctx: Planning, individual: Sequence[IndividualProduct], K: int | None):
    """Up to R_selec joint lassos made of individual ones; (invalid moves, lassos) of the best, or None."""
    ts = time.perf_counter()
    sel = select(ctx.ab, individual, ctx.R_selec, ctx.seed, K)
    best = sel.best
    conflicts = describe_conflicts(ctx.ab, best[0]) if best is not None and best[0] else None
    ctx.report(StepReport("3", "selection of individual accepting lassos", seconds=time.perf_counter() - ts,
                          outcome=(f"consistent joint lasso at attempt {sel.attempts}" if sel.consistent else
                                   f"{sel.attempts} joint lassos (R_selec = {ctx.R_selec}), none consistent"
                                   + (f"; best has {conflicts}" if conflicts else "")),
                          detail={"attempts": sel.attempts, "R_selec": ctx.R_selec}),
               None if sel.consistent else f"best of {sel.attempts} joint lassos has {conflicts or 'no lassos'}")
    return best


# -- Step 3b --------------------------------------------------------------------------------------------
def step3b(ctx: Planning, best, K: int | None) -> list[AgentLasso] | None:
    """Replanning against the others' fixed lasso, in turn, then from Step 3's best joint lasso
    (`best`, may be None); the consistent joint lasso or None."""
    ts = time.perf_counter()
    formulas = [a.formula for a in ctx.scenario.agents]
    tries = []
    out = replan_in_turn(ctx.ab, ctx.automata, formulas, ctx.max_states, K)
    tries.append(("in turn", out))
    if not out.consistent and best is not None:
        out = replan_lassos(ctx.ab, ctx.automata, formulas, best, ctx.max_states, K)
        tries.append(("from Step 3", out))
    if tries[-1][1].consistent:
        outcome = f"consistent ({tries[-1][0]})"
    else:
        outcome = "; ".join(f"{name}: " + (f"still {describe_conflicts(ctx.ab, o.bad)}" if o.lassos else "an agent "
                                           "has no accepting lasso against the others'") for name, o in tries)
    ctx.report(StepReport("3b", "replanning against neighbours' lassos", sum(o.states for _, o in tries),
                          sum(o.transitions for _, o in tries), time.perf_counter() - ts, outcome,
                          {"replans": sum(o.replans for _, o in tries), "starts": [name for name, _ in tries]}),
               None if tries[-1][1].consistent else f"replanning {outcome}")
    return tries[-1][1].lassos if tries[-1][1].consistent else None


# -- Step 4 ---------------------------------------------------------------------------------------------
def step4(ctx: Planning, individual: Sequence[IndividualProduct], K: int | None) -> list[AgentLasso] | None:
    """The pruned on-the-fly lasso search of T_p ⊗ A_1 ⊗ … ⊗ A_N (complete within the bound)."""
    ts = time.perf_counter()
    res = joint_search(ctx.ab, individual, ctx.max_states, None if K is None else K - 1, ctx.progress)
    ctx.report(StepReport("4", "centralized product Büchi WTS T_p ⊗ A_1 ⊗ … ⊗ A_N, lasso search (pruned by Step 2)",
                                res.states, res.transitions, time.perf_counter() - ts,
                                ("accepting lasso found" if res.lassos else
                                 "no accepting lasso" + ("" if K is None else f" within {K - 1} steps of the start"))
                                + f" ({res.rate:.0f} joint states/s)",
                                {"engine": "pruned-lasso", "states_per_second": round(res.rate, 1)}))
    return res.lassos


# -- assembly -------------------------------------------------------------------------------------------
def assemble(ctx: Planning, K: int | None, producer: str, lassos: Sequence[AgentLasso]) -> Plan:
    """The plan of a joint lasso, re-checked: its cells are a run of T_p forever (prefix, cycle,
    wrap-around), each automaton run replays and accepts, each agent's lasso word satisfies φ_i."""
    ab = ctx.ab
    cells = joint_cells(lassos)
    k0 = lassos[0].loop_start
    P = len(cells[0])
    if any(x.loop_start != k0 or len(x.codes) != P for x in lassos):
        raise InternalCheckError("planner: the agents' lassos do not loop together")
    bad = lasso_violations(ab, cells, k0)
    if bad:
        raise InternalCheckError(f"planner: the joint lasso is not a run of the product WTS: {bad[0].describe(ab)}")
    agents = []
    for i, (x, agent) in enumerate(zip(lassos, ctx.scenario.agents)):
        run = x.run()
        word = run.automaton_words[0]
        if (len(word.prefix), len(word.loop)) != (k0, P - k0) or word.shift != (P - k0) * ab.dt:
            raise InternalCheckError(f"planner: agent {agent.name}'s word does not follow the joint lasso")
        if not evaluate(agent.formula, word):
            raise InternalCheckError(f"planner: agent {agent.name}'s lasso word violates {agent.formula_text}")
        positions = tuple(Position(run.times[j], cells[i][j], run.locations[0][j], tuple(run.valuations[0][j]))
                          for j in range(P))
        agents.append(AgentPlan(agent.name, agent.formula_text, ctx.automata[i].name, tuple(cells[i]), positions, k0,
                                word, True, True))
    return ctx.finish(True, "lasso", K, agents=tuple(agents), produced_by=producer, loop=Loop("wts-cycle", k0, P - k0))
