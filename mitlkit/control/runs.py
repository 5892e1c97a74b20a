"""The discrete plan being lifted: a `Plan` (mitlkit.synthesis.result) loaded, matched against the
scenario and checked move by move against the product WTS.

Public interface (stable; `mitlkit.control.simulate` builds on it)::

    plan = load_plan(scenario, plan, abstraction, source="plan.json")   # Plan; InputError naming the key
    moves(plan)                                                         # [(k, k')]: the lasso's moves
    validate_transitions(abstraction, plan, source)                     # every move a T_p transition

A plan is a lasso of the product WTS T_p (Def. product_TS): each agent's cells list the prefix
l(0..k0−1) and one cycle l(k0..k0+c−1), l(k0+c+j) = l(k0+j) (`Plan.cells_at`). For the real loop
kinds ("wts-cycle", "wts-self-loop") every move, the wrap-around l(k0+c−1) → l(k0) included, must be
a transition of T_p; a "horizon-closure" plan's wrap-around is the planner's assumption after the
horizon, not a move.
"""
from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from ..datafiles import read_data
from ..errors import InputError
from ..scenario import Scenario
from ..synthesis.plan_json import read_plan
from ..synthesis.result import Plan
from ..synthesis.team import separation_pairs


def load_plan(scenario: Scenario, plan: Any, ab, source: str = "plan") -> Plan:
    """The plan (a path to plan.json, its JSON object, or a `Plan`) read by `read_plan` and
    matched against the scenario: its agents, formulas and δt, cells in range, the initial cells.

    Raises
    ------
    InputError
        ``"<source>: <key>"`` naming the first offending key (also for a plan recording no plan).
    """
    if isinstance(plan, (str, Path)):
        plan, source = read_data(plan), str(plan)
    elif isinstance(plan, Plan):
        plan = plan.to_json()
    return read_plan(plan, source, scenario=scenario, ncell=len(ab.cells),
                          initial_cells=ab.initial_configuration())


def moves(plan: Plan) -> list[tuple[int, int]]:
    """The plan's moves (k, k'): k → k+1 along the listed positions, then, for a real loop, the
    wrap-around from the last listed position back to the cycle's start."""
    loop = plan.found_loop
    P = loop.positions
    return [(k, k + 1) for k in range(P - 1)] + ([(P - 1, loop.start)] if loop.real else [])


def transition_error(ab, plan: Plan, k: int, k_next: int, source: str = "plan") -> InputError | None:
    """Why the joint move from position k to k_next is not a product-WTS transition, or None."""
    joint = plan.cells_at(k)
    nxt = plan.cells_at(k_next)
    wrap = "" if k_next == k + 1 else f" (the cycle's wrap-around from position {k} back to {k_next})"
    if ab.well_posedness == "joint":
        m = ab.joint_input_bound_margins(joint)
        if np.any(m < 0):
            a = int(np.argmin(m))
            return InputError(f"{source}: agents[{a}].cells[{k}]",
                              f"joint configuration {list(joint)} at step {k} fails the joint input-bound check "
                              f"(margin {float(m[a]):.4g}); in 'joint' mode it has no successors{wrap}")
    for i, agent in enumerate(plan.agents):
        cell, nbs = ab.configuration(i, joint)
        succ = ab.successors_under(i, cell, nbs)
        if nxt[i] not in succ:
            p, r = ab.ball(i, cell, nbs)
            why = (f"its tube from cell {cell} meets an obstacle" if nxt[i] in ab.geometric_successors(i, cell, nbs) else
                   f"it does not meet the reachable ball B({np.round(p, 6).tolist()}, {r:.6g})")
            return InputError(f"{source}: agents[{i}].cells[{k_next}]",
                              f"cell {nxt[i]} is not a successor of agent {agent.name!r} in configuration "
                              f"{[cell, *nbs]} at step {k}{wrap}: {why}"
                              + ("" if succ else " (the configuration has no successors)"))
    for i, j in separation_pairs(ab, joint, nxt):
        return InputError(f"{source}: agents[{i}].cells[{k_next}]",
                          f"the move of agents {plan.agents[i].name!r} and {plan.agents[j].name!r} from step {k}{wrap} "
                          f"may bring them closer than the separation {ab.separation:g}")
    return None


def validate_transitions(ab, plan: Plan, source: str = "plan") -> None:
    """Every move of `moves(plan)` must be a transition of the product WTS; else InputError.

    Agent i's move k → k' needs l_i(k') ∈ Post_i(l_i(k), pr_i(l(k))); in the abstraction's "joint"
    mode a joint configuration failing the joint input-bound check has no successors.
    """
    for k, k_next in moves(plan):
        err = transition_error(ab, plan, k, k_next, source)
        if err is not None:
            raise err
