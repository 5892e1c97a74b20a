"""Lifting planned runs to the paper's feedback laws (Sec. "Abstraction", Step 5).

Public interface (stable; `mitlkit plan --simulate` and `mitlkit simulate` build on it)::

    ctrl = lift_plan(abstraction, runs, steps)    # PlanController: laws[k][i], k = 0..steps−1
    law = ctrl.law(i, k)                          # TransitionLaw of agent i at step k
    V = ctrl.step_input(k, x_k)                   # all agents' inputs V(t, x) on step k
    V = ctrl.input(t, x, held)                    # the whole plan as a piecewise controller
    rows = waypoints(abstraction, plan)           # per agent and step: time, cell, centre, point reached

Every step k of the runs (a cycle plan unrolled as far as asked) gets, per agent, the one feedback
law of `mitlkit.abstraction.law` for the move l_i(k) → l_i(k+1) under the configuration pr_i(l(k)):
the same law whose input bound the abstraction's well-posedness checks certify.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Sequence

import numpy as np

from ..abstraction.law import TransitionLaw, transition_law
from ..logic.words import fraction_to_json
from ..synthesis.result import Plan
from .targets import fit_targets


@dataclass(frozen=True, eq=False)
class PlanController:
    """The lifted plan: `laws[k][i]` is agent i's feedback on [kδt, (k+1)δt], k = 0..K−1."""

    laws: tuple[tuple[TransitionLaw, ...], ...]
    laplacian: np.ndarray
    dt: float

    @property
    def steps(self) -> int:
        return len(self.laws)

    def law(self, i: int, k: int) -> TransitionLaw:
        return self.laws[k][i]

    def step_input(self, k: int, x_k: np.ndarray) -> Callable[[float, np.ndarray], np.ndarray]:
        """All agents' inputs V(t, x) (shape like x: (..., N, n)) on step k, from states x_k at kδt."""
        laws = self.laws[k]
        C = np.stack([l.c_i for l in laws])
        Fc = np.stack([l.f_c for l in laws])
        LW = np.stack([l.lam_w for l in laws])
        const = Fc + (C - np.asarray(x_k, dtype=float)) / self.dt + LW
        lap = self.laplacian

        def V(t: float, x: np.ndarray) -> np.ndarray:
            fx = -np.einsum("ij,...jk->...ik", lap, np.asarray(x, dtype=float))   # f_i(x_i, x_J), actual
            return const - fx

        return V

    def input(self, t: float, x: np.ndarray, held: Sequence[np.ndarray]) -> np.ndarray:
        """The whole plan as a piecewise controller: V(t, x) on step k = ⌊t/δt⌋ with `held[k]` = x(kδt)."""
        k = min(max(int(np.floor(t / self.dt + 1e-9)), 0), self.steps - 1)
        return self.step_input(k, held[k])(t, x)


def lift_plan(ab, plan: Plan, steps: int | None = None) -> PlanController:
    """One `TransitionLaw` per agent and step k = 0..steps−1 (Step 5 of the synthesis procedure).

    `steps` defaults to the moves along the listed positions (k0 + c − 1); a real cycle can be
    lifted beyond them (`Plan.cells_at` unrolls the lasso). Laws of repeated moves are built once,
    with end points fitted to the agents' input bounds along the prefix and two periods of a real
    cycle (every state a recurring move starts from; `mitlkit.control.targets`), so the laws do not
    depend on `steps`.
    """
    loop = plan.found_loop
    K = loop.positions - 1 if steps is None else steps
    fit = loop.start + 2 * loop.length if loop.real else loop.positions - 1
    keys = [(loop.canonical(k), loop.canonical(k + 1)) for k in range(max(K, fit))]
    made: dict[tuple[int, int], tuple[TransitionLaw, ...]] = {}
    for k, key in enumerate(keys):
        if key not in made:
            joint, nxt = plan.cells_at(k), plan.cells_at(k + 1)
            confs = [ab.configuration(i, joint) for i in range(len(joint))]
            made[key] = tuple(transition_law(ab, i, cell, nbrs, nxt[i]) for i, (cell, nbrs) in enumerate(confs))
    x0 = np.array([a.position for a in ab.scenario.agents], dtype=float)
    made = fit_targets(ab, made, keys[:fit], x0)
    return PlanController(tuple(made[key] for key in keys[:K]), ab.graph.laplacian.copy(), float(ab.dt))


def waypoints(ab, plan: Plan) -> list[list[dict]]:
    """Per agent and listed position k: the time kδt, the cell, its centre c_l and the point x_i(kδt)
    the lifted laws reach there (the start position at k = 0, the end point y of the move into it after)."""
    ctrl = lift_plan(ab, plan)
    x0 = [a.position for a in ab.scenario.agents]
    out = []
    for i, agent in enumerate(plan.agents):
        rows = []
        for k, cell in enumerate(agent.cells):
            point = x0[i] if k == 0 else ctrl.law(i, k - 1).y
            rows.append({"time": fraction_to_json(k * plan.dt), "cell": int(cell),
                         "centre": [round(float(x), 9) for x in ab.cells.centres[cell]],
                         "point": [round(float(x), 9) for x in point]})
        out.append(rows)
    return out


def waypoints_text(plan: Plan, rows: list[list[dict]]) -> str:
    """The summary's waypoint lines: per agent, 't=<time> c<cell> (<point>)' for every listed position."""
    lines = ["waypoints (time, cell, the point reached there; cell centres in plan.json):"]
    for agent, agent_rows in zip(plan.agents, rows):
        pts = " ".join(f"t={r['time']} c{r['cell']} ({', '.join(f'{x:.4g}' for x in r['point'])})" for r in agent_rows)
        lines.append(f"  {agent.name}: {pts}")
    return "\n".join(lines) + "\n"
