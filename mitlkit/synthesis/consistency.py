"""Consistency of individual runs (paper Def. consistent_runs): together they must be a run of T_p.

Agent i's move at step k is valid iff l_i(k+1) ∈ Post_i(l_i(k), (l_i(k), l_J(k))) with l_J(k) its
neighbours' actual cells at step k (Def. product_TS); in "joint" well-posedness mode the joint
configuration l(k) must also pass the joint input-bound check (the product WTS gives failing
configurations no successors). With a team separation D, every two agents' moves must keep them
≥ D apart throughout the step (`team.separation_pairs`).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from ..abstraction.abstraction import Abstraction
from .team import separation_pairs


@dataclass(frozen=True)
class Violation:
    """Agent `agent`'s move `cell → target` at step `step` is not allowed (`reason`)."""

    agent: int
    step: int
    cell: int
    target: int
    neighbour_cells: tuple[int, ...]
    reason: str  # "move" (not a successor), "joint-check" (joint input bound fails) or "separation"
    other: int | None = None  # "separation": the agent it comes too close to

    def describe(self, ab: Abstraction) -> str:
        name = ab.scenario.agents[self.agent].name
        if self.reason == "joint-check":
            return f"step {self.step}: joint configuration fails the joint input-bound check (agent {name})"
        if self.reason == "separation" and self.other is not None:
            return (f"step {self.step}: agents {name} and {ab.scenario.agents[self.other].name} may come closer than "
                    f"the separation {ab.separation:g} (c{self.cell} → c{self.target})")
        return (f"step {self.step}: agent {name} c{self.cell} → c{self.target} is not allowed with its "
                f"neighbours at {', '.join(f'c{c}' for c in self.neighbour_cells) or '(none)'}")


def describe_conflicts(ab: Abstraction, bad: Sequence[Violation], shown: int = 3) -> str:
    """Which agents and which moves conflict, in one line: the count, the agents, the first `shown` moves."""
    names = sorted({ab.scenario.agents[v.agent].name for v in bad})
    first = "; ".join(v.describe(ab) for v in bad[:shown])
    more = f"; and {len(bad) - shown} more" if len(bad) > shown else ""
    return f"{len(bad)} invalid move(s) of agent(s) {', '.join(names)}: {first}{more}"


def violations(ab: Abstraction, cells: Sequence[Sequence[int]], horizon: int) -> list[Violation]:
    """Every invalid move of the agents' cell sequences `cells[i][0..horizon]` (empty: consistent)."""
    return _invalid_moves(ab, cells, [(k, k + 1) for k in range(horizon)])


def lasso_violations(ab: Abstraction, cells: Sequence[Sequence[int]], loop_start: int) -> list[Violation]:
    """Every invalid move of the lasso whose positions 0..P−1 are `cells[i]` and whose last position
    steps back to `loop_start`: the prefix, the cycle and the wrap-around P−1 → loop_start, which
    is reported as step P−1 with target `cells[i][loop_start]` (empty: a run of T_p forever)."""
    P = len(cells[0])
    if any(len(c) != P for c in cells) or not 0 <= loop_start < P:
        raise ValueError(f"a lasso needs equally long cell sequences and a loop start in 0..{P - 1}")
    return _invalid_moves(ab, cells, [(k, k + 1) for k in range(P - 1)] + [(P - 1, loop_start)])


def _invalid_moves(ab: Abstraction, cells: Sequence[Sequence[int]], moves: Sequence[tuple[int, int]]) -> list[Violation]:
    out = []
    for k, k2 in moves:
        column = [int(cells[i][k]) for i in range(ab.N)]
        if ab.well_posedness == "joint":
            margins = ab.joint_input_bound_margins(column)
            if np.any(margins < 0):
                a = int(np.argmin(margins))
                out.append(Violation(a, k, column[a], int(cells[a][k2]), (), "joint-check"))
        for i in range(ab.N):
            nbrs = tuple(column[j] for j in ab.neighbours(i))
            if int(cells[i][k2]) not in ab.successors_under(i, column[i], nbrs):
                out.append(Violation(i, k, column[i], int(cells[i][k2]), nbrs, "move"))
        for i, j in separation_pairs(ab, column, [int(cells[i][k2]) for i in range(ab.N)]):
            out.append(Violation(i, k, column[i], int(cells[i][k2]), (), "separation", j))
    return out


def stays_put(ab: Abstraction, joint: Sequence[int]) -> bool:
    """Whether T_p has the self-loop l → l at joint configuration `joint` (every agent may stay)."""
    if ab.well_posedness == "joint" and np.any(ab.joint_input_bound_margins(list(joint)) < 0):
        return False
    if separation_pairs(ab, joint, joint):
        return False
    return all(int(joint[i]) in ab.successors_under(i, *ab.configuration(i, joint)) for i in range(ab.N))
