"""Horizon-indexed transition systems the planner searches (see docs/synthesis.md, "Horizon").

Every system here has states `(k, s)`: step k ∈ 0..H and a state s of the underlying WTS, so a
run's step index is part of its state and all runs are aligned in time (τ(k) = k δt). Steps
k < H follow the underlying WTS; at k = H each state has exactly one outgoing transition, the
*horizon closure* `(H, s) → (H, s)` of weight δt with action `CLOSURE`: the WTS beyond the
horizon is not explored, and the infinite word repeats the last letter. Whether that loop is also
a real transition of the WTS (every agent may stay in its cell) is reported by the planner.

- `HorizonTS(ts, H, dt)`: any `TransitionSystem` unrolled (used for the product WTS T_p).
- `LayeredAgentTS`: agent i's WTS T_i whose action at step k is restricted to the neighbour
  configurations met at step k (an over-approximation of the projection of T_p at step k).
- `FixedNeighboursTS`: agent i's moves given its neighbours' fixed cell sequences (replanning).
"""
from __future__ import annotations

import itertools
from fractions import Fraction
from typing import Callable, Hashable, Sequence

import numpy as np

from ..abstraction.abstraction import Abstraction, moves_task
from ..executor import AgentExecutor, run_per_agent

CLOSURE = "horizon-closure"


class HorizonTS:
    """`ts` unrolled to `horizon` steps with the horizon closure at step H (module docstring)."""

    def __init__(self, ts, horizon: int, dt: Fraction, name: str = "T"):
        self.ts = ts
        self.horizon = horizon
        self.dt = Fraction(dt)
        self.name = name
        self.expanded = 0

    def initial_states(self) -> tuple[tuple[int, Hashable], ...]:
        return tuple((0, s) for s in self.ts.initial_states())

    def label(self, state) -> frozenset[str]:
        return frozenset(self.ts.label(state[1]))

    def successors(self, state):
        k, s = state
        if k >= self.horizon:
            return ((CLOSURE, state, self.dt),)
        self.expanded += 1
        return tuple((a, (k + 1, t), w) for a, t, w in self.ts.successors(s))

    def weights(self) -> tuple[Fraction, ...]:
        return (self.dt,)


def neighbour_reachable_cells(ab: Abstraction, horizon: int, progress: Callable[[int], None] | None = None,
                              executor: AgentExecutor | None = None
                              ) -> tuple[list[list[dict[int, list]]], list[list[set[int]]]]:
    """Per agent and step k, the moves agent i can make with its neighbours at cells reachable at step k.

    R_i(0) = {initial cell}; at step k agent i may be at any l_i ∈ R_i(k) with each neighbour j at
    any l_j ∈ R_j(k) (all combinations), and R_i(k+1) collects the successors. Returns (allowed,
    cells): allowed[i][k] maps a cell to [(configuration, (target,))], one configuration per target
    (the first found), and cells[k][i] = R_i(k). By induction on k, every joint state reachable in
    T_p in k steps has l_i ∈ R_i(k), and its moves are allowed: an over-approximation of agent i's
    projection of T_p that never builds T_p. The moves come from `Abstraction.neighbour_moves`
    (Minkowski sums of the neighbours' cell sets, never enumerating their combinations; each
    listed configuration is checked); in "agent" well-posedness mode `successors_under` is called
    per configuration instead (its input-bound check removes transitions).
    """
    N = ab.N
    cells: list[list[set[int]]] = [[{ab.initial_cell(i)} for i in range(N)]]
    per_agent: list[list[dict[int, list]]] = [[] for _ in range(N)]
    for k in range(horizon):
        nxt: list[set[int]] = [set() for _ in range(N)]
        if ab.well_posedness != "agent":  # the agents' moves are independent tasks (on `executor`)
            tasks = [(i, sorted(cells[k][i]), [cells[k][j] for j in ab.neighbours(i)]) for i in range(N)]
            computed = run_per_agent(executor, moves_task, ab, tasks)
        for i in range(N):
            nbrs = ab.neighbours(i)
            own = np.array(sorted(cells[k][i]), dtype=np.int64)
            layer: dict[int, list] = {}
            if ab.well_posedness == "agent":
                combos = np.array(list(itertools.product(*(sorted(cells[k][j]) for j in nbrs))), dtype=np.int64)
                combos = combos.reshape(len(combos), len(nbrs))
                for cell in own.tolist():
                    seen: dict[int, tuple] = {}
                    for combo in combos.tolist():
                        for t in ab.successors_under(i, cell, combo):
                            seen.setdefault(int(t), (cell, *combo))
                    if seen:
                        layer[cell] = [(a, (t,)) for t, a in sorted(seen.items())]
                        nxt[i].update(seen)
            else:  # Minkowski sums of the neighbours' cell sets: no enumeration (abstraction/cover.py)
                for cell, lst in computed[i].items():
                    layer[cell] = [(a, (t,)) for a, t in lst]
                    nxt[i].update(t for _, t in lst)
            per_agent[i].append(layer)
        cells.append(nxt)
        if progress is not None:
            progress(k + 1)
    return per_agent, cells


class LayeredAgentTS:
    """T_i over states (k, cell); at step k only configurations whose neighbours are at cells of R_j(k).

    Each target cell is offered once, with the first configuration that allows it as its action
    (the search needs which cells follow, not every configuration that leads there).
    """

    def __init__(self, ab: Abstraction, i: int, allowed: Sequence[dict[int, list]], horizon: int):
        self.ab = ab
        self.agent = i
        self.allowed = allowed
        self.horizon = horizon
        self.dt = ab.dt
        self.name = f"T_{ab.scenario.agents[i].name}"

    def initial_states(self):
        return ((0, self.ab.initial_cell(self.agent)),)

    def label(self, state) -> frozenset[str]:
        return self.ab.label(self.agent, state[1])

    def successors(self, state):
        k, cell = state
        if k >= self.horizon:
            return ((CLOSURE, state, self.dt),)
        out: dict[int, tuple] = {}  # one transition per target: the first configuration allowing it
        for action, targets in self.allowed[k].get(cell, ()):
            for t in targets:
                out.setdefault(t, action)
        return tuple((a, (k + 1, t), self.dt) for t, a in out.items())

    def weights(self) -> tuple[Fraction, ...]:
        return (self.dt,)


class FixedNeighboursTS:
    """Agent i's moves (Def. consistent_runs) given every other agent's fixed cells per step.

    From (k, cell), k < H, agent i moves to `successors_under(i, cell, neighbours' cells at k)`,
    provided (k, cell) keeps valid every neighbour move at step k that was valid with i's old cell
    and, in "joint" well-posedness mode, the joint input-bound check at step k. Moves of other
    agents that were already invalid are left to their own replanning: the number of invalid moves
    never grows, and agent i's own moves all become valid.
    """

    def __init__(self, ab: Abstraction, i: int, cells: Sequence[Sequence[int]], horizon: int):
        self.ab = ab
        self.agent = i
        self.cells = [list(c) for c in cells]
        self.horizon = horizon
        self.dt = ab.dt
        self.name = f"T_{ab.scenario.agents[i].name}|neighbours fixed"
        self._valid_before = []
        for k in range(horizon):
            row = {}
            for j in ab.neighbours(i):
                row[j] = _move_ok(ab, j, k, self.cells)
            self._valid_before.append(row)

    def initial_states(self):
        return ((0, self.ab.initial_cell(self.agent)),)

    def label(self, state) -> frozenset[str]:
        return self.ab.label(self.agent, state[1])

    def admissible(self, k: int, cell: int) -> bool:
        """Whether agent i at `cell` at step k keeps the neighbours' valid moves valid (and the joint check)."""
        ab, i = self.ab, self.agent
        column = [self.cells[j][k] if j != i else cell for j in range(ab.N)]
        for j, ok in self._valid_before[k].items():
            if ok:
                nbrs = [column[m] for m in ab.neighbours(j)]
                if self.cells[j][k + 1] not in ab.successors_under(j, self.cells[j][k], nbrs):
                    return False
        if ab.well_posedness == "joint" and np.any(ab.joint_input_bound_margins(column) < 0):
            return False
        return True

    def successors(self, state):
        k, cell = state
        if k >= self.horizon:
            return ((CLOSURE, state, self.dt),)
        if not self.admissible(k, cell):
            return ()
        ab, i = self.ab, self.agent
        nbrs = tuple(self.cells[j][k] for j in ab.neighbours(i))
        action = (cell, *nbrs)
        return tuple((action, (k + 1, t), self.dt) for t in ab.successors_under(i, cell, nbrs))

    def weights(self) -> tuple[Fraction, ...]:
        return (self.dt,)


def _move_ok(ab: Abstraction, j: int, k: int, cells: Sequence[Sequence[int]]) -> bool:
    nbrs = [cells[m][k] for m in ab.neighbours(j)]
    return cells[j][k + 1] in ab.successors_under(j, cells[j][k], nbrs)
