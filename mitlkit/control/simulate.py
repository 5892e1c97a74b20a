"""Closed-loop simulation of the coupled system under a lifted plan, with the checks of DESIGN.md §6.

Public interface (stable; `mitlkit plan --simulate` calls it)::

    report = simulate_plan(scenario, plan, samples=0)    # -> SimulationReport (never raises on a failed check)
    report.ok, report.failures, report.summary(), report.to_json()
    report.raise_on_failure()                            # SimulationCheckFailed if a check failed

`plan` is the plan JSON written by `mitlkit plan` (a dict, or a path to the file), the planner's
`Plan` (anything with `to_json()`), or a `PlannedRuns`. Keyword options: `seed` (random initial
points), `abstraction` (reuse one), `validate` (reject plans whose steps are not product-WTS
transitions with an InputError; False simulates them anyway so the checks show what goes wrong),
`grid` (input-check points per step), `rtol`/`atol` (solve_ivp).

All agents are integrated together, ẋ_i = −Σ_{j∈N(i)} (x_i − x_j) + v_i, with scipy `solve_ivp`
(DOP853), restarted at every kδt with the step's feedback laws; each law uses the actual neighbour
states along the solution. Checks, per initial point ("sample") and agent:

* cell    — x_i(kδt) lies in the planned cell (margin: distance to the cell's boundary, > 0 inside);
* target  — x_i(kδt) equals the law's end point y (the paper's claim that the feedback steers every
            start point of the cell to y whatever the neighbours do), to 1e-7 relative;
* input   — ||v_i(t)|| ≤ v_max on a grid of `grid`+1 points per step (margin: v_max − max ||v_i||).
            Under the lifted laws every ẋ_j is constant on a step, so x(t) is affine, v_i(t) =
            const − f_i(x(t)) is affine and ||v_i(t)|| convex: its maximum is at a step end, which
            the grid contains; the grid's inner points guard against integration errors;
* formula — the timed service word sampled at kδt (Λ_i(x_i(kδt)): the agent's services whose region
            contains the point) satisfies φ_i by `mitlkit.logic.semantics.evaluate`, as a lasso word
            with the planned word's prefix/loop split, times and shift.

The lasso's loop: the planner closes every run after step H by staying in the last cell. When those
closing steps are product-WTS transitions ("wts-self-loop"), the simulation follows them around the
loop once and then the loop's first step again: every law's end point y depends only on the
configuration, not on the start point, so from the first loop iteration on the states at kδt are
periodic; a "periodic" check confirms it and the formula is checked on that exact infinite sampled
word. Otherwise (the planner's "horizon-closure") only the planned steps are simulated and the
word after step H repeats the last sampled letter, as the planner's does.

With `samples=K > 0` the simulation also starts from the 2^n corners of the initial cells (all
agents at the same corner pattern) and from K points drawn uniformly in the initial cells.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from fractions import Fraction
from pathlib import Path
from typing import Any

import numpy as np
from scipy.integrate import solve_ivp

from ..datafiles import read_data
from ..errors import SimulationCheckFailed
from ..logic.parser import parse
from ..logic.semantics import evaluate
from ..logic.words import LassoWord
from ..scenario import Scenario
from .feedback import (PlanController, PlannedRuns, box_margin, lift_plan, loop_is_physical, planned_runs,
                       validate_transitions)

CHECKS = ("cell", "target", "input", "formula")


@dataclass(frozen=True)
class Check:
    """One check of one sample, agent and step; `margin` > 0 is slack (None for formula checks)."""

    sample: int
    agent: str
    step: int
    check: str
    ok: bool
    margin: float | None
    detail: str = ""

    def describe(self, labels: tuple[str, ...] = ()) -> str:
        who = labels[self.sample] if self.sample < len(labels) else f"sample {self.sample}"
        m = "" if self.margin is None else f" (margin {self.margin:.3g})"
        at = "" if self.check == "formula" else f"step {self.step}, "
        return f"agent {self.agent}, {at}{self.check} check failed [{who}]{m}: {self.detail}"


@dataclass(frozen=True, eq=False)
class SimulationReport:
    """What a simulation did and found: trajectories of every sample and the outcome of every check.

    `t` (T,) is the time grid (step by step, grid+1 points each: every kδt inside the horizon
    appears twice, as the end of step k−1 and the start of step k, so the inputs' jumps show),
    `x` (S, T, N, n) the states on it, `v_norm` (S, T, N) the input norms, `x_k` (S, K+1, N, n) the states at kδt, `words[s][i]` agent i's sampled lasso word of
    sample s; sample 0 starts from the scenario's initial positions.
    """

    scenario: str
    agents: tuple[str, ...]
    v_max: float
    dt: Fraction
    runs: PlannedRuns
    controller: PlanController
    labels: tuple[str, ...]
    t: np.ndarray
    x: np.ndarray
    v_norm: np.ndarray
    x_k: np.ndarray
    words: tuple[tuple[LassoWord, ...], ...]
    checks: tuple[Check, ...]
    seconds: float
    notes: tuple[str, ...] = ()
    integrator: dict = field(default_factory=dict)
    plan_positions: int = 0          # P, the positions of the plan (runs may be unrolled beyond it)
    loop_physical: bool = False      # the lasso's closing steps are transitions and were simulated
    planned_steps: int = 0           # the transitions the plan lists (its horizon H)

    @property
    def ok(self) -> bool:
        return all(c.ok for c in self.checks)

    @property
    def failures(self) -> tuple[Check, ...]:
        return tuple(c for c in self.checks if not c.ok)

    @property
    def samples(self) -> int:
        return len(self.labels)

    def worst(self, check: str, agent: str | None = None, from_step: int = 0) -> float | None:
        """The smallest margin of one kind of check (over samples, steps ≥ from_step, agents unless given)."""
        ms = [c.margin for c in self.checks if c.check == check and c.margin is not None
              and (agent is None or c.agent == agent) and c.step >= from_step]
        return min(ms) if ms else None

    def raise_on_failure(self) -> "SimulationReport":
        if not self.ok:
            raise SimulationCheckFailed(self)
        return self

    def agent_summary(self) -> list[dict]:
        """Per agent: worst landing margin (steps ≥ 1; corners start on the boundary), target error, input slack."""
        out = []
        for i, a in enumerate(self.agents):
            cs = [c for c in self.checks if c.agent == a]
            out.append({
                "agent": a,
                "cell_margin": self.worst("cell", a, from_step=1 if self.runs.steps else 0),
                "target_error": self._target_error(a),
                "input_slack": self.worst("input", a),
                "max_input": float(self.v_norm[:, :, i].max()) if self.v_norm.size else 0.0,
                "formula": all(c.ok for c in cs if c.check == "formula"),
                "failures": sum(not c.ok for c in cs),
            })
        return out

    def _target_error(self, agent: str) -> float | None:
        i = self.agents.index(agent)
        if self.runs.steps == 0:
            return None
        ys = np.stack([self.controller.law(i, k).y for k in range(self.runs.steps)])   # (K, n)
        return float(np.max(np.linalg.norm(self.x_k[:, 1:, i, :] - ys[None], axis=-1)))

    def summary(self) -> str:
        """A human-readable table and verdict (one line per agent, then failures)."""
        extra = self.runs.steps - self.planned_steps
        loop = f" + {extra} closing the loop" if extra > 0 else ""
        lines = [f"simulation of {self.scenario}: {len(self.agents)} agents, {self.planned_steps} planned "
                 f"steps{loop} of δt = {self.dt}, {self.samples} initial point(s), {len(self.checks)} checks, "
                 f"{self.seconds:.2f} s"]
        lines.append(f"{'agent':<8} {'cell margin':>12} {'target err':>11} {'max ||v||':>10} {'v_max':>7} "
                     f"{'slack':>9} {'formula':>8}")
        for row in self.agent_summary():
            te = row["target_error"]
            lines.append(f"{row['agent']:<8} {_f(row['cell_margin']):>12} {_f(te):>11} {row['max_input']:>10.4g} "
                         f"{self.v_max:>7.4g} {_f(row['input_slack']):>9} {'yes' if row['formula'] else 'NO':>8}")
        lines.extend(self.notes)
        if self.ok:
            lines.append("all checks passed")
        else:
            fails = self.failures
            lines.append(f"FAILED: {len(fails)} check(s)")
            lines.extend("  " + c.describe(self.labels) for c in fails[:10])
            if len(fails) > 10:
                lines.append(f"  ... and {len(fails) - 10} more")
        return "\n".join(lines)

    def to_json(self) -> dict:
        return {
            "scenario": self.scenario,
            "ok": self.ok,
            "planned_steps": self.planned_steps,
            "simulated_steps": self.runs.steps,
            "loop_physical": self.loop_physical,
            "dt": str(self.dt),
            "v_max": self.v_max,
            "samples": list(self.labels),
            "checks": len(self.checks),
            "seconds": round(self.seconds, 4),
            "agents": self.agent_summary(),
            "failures": [{"sample": self.labels[c.sample], "agent": c.agent, "step": c.step, "check": c.check,
                          "margin": c.margin, "detail": c.detail} for c in self.failures],
            "nominal": {a: {"cells": list(self.runs.cells[i]),
                            "states": np.round(self.x_k[0, :, i, :], 9).tolist(),
                            "word": self.words[0][i].to_json()} for i, a in enumerate(self.agents)},
            "notes": list(self.notes),
            "integrator": self.integrator,
        }


def _f(x: float | None) -> str:
    return "-" if x is None else f"{x:.4g}"


# -- helpers -----------------------------------------------------------------------------------
def _load_plan(plan: Any, source: str) -> tuple[Any, str]:
    if isinstance(plan, (str, Path)):
        return read_data(plan), str(plan)
    return plan, source


def services_at(scenario: Scenario, i: int, point) -> frozenset[str]:
    """Λ_i(x): agent i's services whose (closed) region contains the point."""
    return frozenset(s for s in scenario.agents[i].services if scenario.region(s).contains(point))


def sampled_word(planned: LassoWord | None, letters: list[frozenset], dt: Fraction) -> tuple[LassoWord, int]:
    """The sampled lasso word with the planned word's prefix/loop split, times and shift.

    Positions beyond the sampled letters repeat the last sampled letter, as the planner's horizon
    closure repeats the last letter; returns (word, number of such repeated positions).
    """
    if planned is None:
        entries = [(k * dt, a) for k, a in enumerate(letters)]
        return LassoWord(tuple(entries[:-1]), (entries[-1],), dt), 0
    m, n = len(planned.prefix), len(planned.loop)
    kept = 0

    def letter(j: int) -> frozenset:
        nonlocal kept
        if j < len(letters):
            return letters[j]
        kept += 1
        return letters[-1]

    prefix = tuple((planned.time(j), letter(j)) for j in range(m))
    loop = tuple((planned.time(m + r), letter(m + r)) for r in range(n))
    return LassoWord(prefix, loop, planned.shift), kept


def initial_points(ab, scenario: Scenario, samples: int, seed: int) -> tuple[np.ndarray, tuple[str, ...]]:
    """(S, N, n) initial states: the scenario's, then (samples > 0) the 2^n corners and K random points."""
    x0 = np.array([a.position for a in scenario.agents], dtype=float)
    pts, labels = [x0], ["nominal"]
    if samples > 0:
        boxes = [ab.cells.box(ab.initial_cell(i)) for i in range(ab.N)]
        n = ab.cells.dimension
        for corner in range(2 ** n):
            bits = [(corner >> d) & 1 for d in range(n)]
            pts.append(np.array([[hi[d] if bits[d] else lo[d] for d in range(n)] for lo, hi in boxes]))
            labels.append("corner " + "".join(map(str, bits)))
        rng = np.random.default_rng(seed)
        for s in range(samples):
            pts.append(np.array([rng.uniform(lo, hi) for lo, hi in boxes]))
            labels.append(f"random {s}")
    return np.stack(pts), tuple(labels)


# -- the simulation ----------------------------------------------------------------------------
def simulate_plan(scenario: Scenario, plan: Any, samples: int = 0, *, seed: int = 0, abstraction=None,
                  source: str = "plan", validate: bool = True, grid: int = 20,
                  rtol: float = 1e-10, atol: float = 1e-12) -> SimulationReport:
    """Lift `plan` to feedback laws, simulate the coupled system and check it (see the module doc)."""
    from ..abstraction.abstraction import Abstraction

    t_start = time.perf_counter()
    ab = abstraction if abstraction is not None else Abstraction(scenario)
    if isinstance(plan, PlannedRuns):
        runs = plan
    else:
        data, src = _load_plan(plan, source)
        runs = planned_runs(scenario, data, src, ncell=len(ab.cells), initial_cells=ab.initial_configuration())
    if validate:
        validate_transitions(ab, runs)
    plan_runs = runs
    physical = loop_is_physical(ab, runs)
    if physical:       # follow the loop once, then its first step again from the periodic state
        runs = runs.unrolled(runs.loop_length + 1)
    else:              # only the planned steps are transitions
        runs = runs.truncated(runs.planned_steps + 1)
    ctrl = lift_plan(ab, runs)
    X0, labels = initial_points(ab, scenario, samples, seed)
    S, N, n = X0.shape
    K = runs.steps
    dt = float(scenario.dt)
    lap = ab.graph.laplacian
    v_max = scenario.v_max
    names = runs.agents

    ts = [] if K else [np.array([0.0])]
    xs = [] if K else [X0[None]]
    vs = [] if K else [np.zeros((1, S, N))]
    x_k = [X0]
    nfev = 0
    input_max = np.zeros((K, S, N))
    X = X0
    for k in range(K):
        V = ctrl.step_input(k, X)
        t0, t1 = k * dt, (k + 1) * dt

        def rhs(t, z, V=V):
            x = z.reshape(S, N, n)
            return (-np.einsum("ij,sjk->sik", lap, x) + V(t, x)).ravel()

        sol = solve_ivp(rhs, (t0, t1), X.ravel(), method="DOP853", rtol=rtol, atol=atol, dense_output=True)
        if not sol.success:  # pragma: no cover - the closed loop is linear; a failure is a bug
            raise RuntimeError(f"solve_ivp failed on step {k}: {sol.message}")
        nfev += sol.nfev
        tg = np.linspace(t0, t1, grid + 1)
        xg = sol.sol(tg).T.reshape(len(tg), S, N, n)
        xg[-1] = sol.y[:, -1].reshape(S, N, n)
        vn = np.linalg.norm(np.stack([V(t, xg[j]) for j, t in enumerate(tg)]), axis=-1)   # (T, S, N)
        input_max[k] = vn.max(axis=0)
        ts.append(tg)          # every step keeps both ends: t = kδt appears twice, v's jump shows
        xs.append(xg)
        vs.append(vn)
        X = xg[-1].copy()
        x_k.append(X)
    t = np.concatenate(ts)
    x = np.concatenate(xs).transpose(1, 0, 2, 3)                     # (S, T, N, n)
    v_norm = np.concatenate(vs).transpose(1, 0, 2)
    x_k_arr = np.stack(x_k).transpose(1, 0, 2, 3)                     # (S, K+1, N, n)

    checks: list[Check] = []
    tol_cell = 1e-9 * max(1.0, float(np.max(np.abs(ab.cells.upper))))
    for s in range(S):
        for i, a in enumerate(names):
            for k in range(K + 1):
                lo, hi = ab.cells.box(runs.cells[i][k])
                p = x_k_arr[s, k, i]
                m = box_margin(p, lo, hi)
                where = int(ab.cells.locate(p)[0])
                checks.append(Check(s, a, k, "cell", m >= -tol_cell, m,
                                    "" if m >= -tol_cell else
                                    f"x = {np.round(p, 6).tolist()} lies outside planned cell {runs.cells[i][k]} "
                                    f"(in cell {where})"))
                if k > 0:
                    law = ctrl.law(i, k - 1)
                    err = float(np.linalg.norm(p - law.y))
                    ok = err <= 1e-7 * max(1.0, float(np.linalg.norm(law.y)))
                    checks.append(Check(s, a, k, "target", ok, -err,
                                        "" if ok else f"x = {np.round(p, 9).tolist()} misses the law's end point "
                                        f"y = {np.round(law.y, 9).tolist()} by {err:.3g}"))
                    slack = v_max - float(input_max[k - 1, s, i])
                    ok = slack >= -1e-9 * v_max
                    checks.append(Check(s, a, k - 1, "input", ok, slack,
                                        "" if ok else f"max ||v|| = {input_max[k - 1, s, i]:.6g} exceeds "
                                        f"v_max = {v_max:g} on [{(k - 1) * dt:g}, {k * dt:g}]"))
    P, L = plan_runs.positions, plan_runs.loop_length
    if physical:
        for s_ in range(S):
            for i, a in enumerate(names):
                err = float(np.linalg.norm(x_k_arr[s_, P + L, i] - x_k_arr[s_, P, i]))
                ok = err <= 1e-9 * max(1.0, float(np.linalg.norm(x_k_arr[s_, P, i])))
                checks.append(Check(s_, a, P + L, "periodic", ok, -err,
                                    "" if ok else f"the state after the second loop closure differs from the first "
                                    f"by {err:.3g}: the continuation is not periodic"))
    words: list[tuple[LassoWord, ...]] = []
    notes: list[str] = []
    if physical:
        notes.append(f"loop: the lasso's closing step(s) are product-WTS transitions; simulated "
                     f"{runs.steps - plan_runs.planned_steps} more step(s): from then on every step starts from the same states (the laws' end points), so "
                     f"the checked word is the exact infinite sampled word")
    else:
        notes.append(f"loop: the steps after position {plan_runs.planned_steps} are not product-WTS transitions "
                     f"(the planner's horizon closure): the system is checked up to "
                     f"{plan_runs.planned_steps * runs.dt}; later positions of the word repeat the last sampled letter")
    formulas = [parse(f) for f in runs.formulas]
    for s_ in range(S):
        row = []
        for i, a in enumerate(names):
            letters = [services_at(scenario, i, x_k_arr[s_, k, i]) for k in range(runs.positions)]
            if physical:
                ent = [(k * runs.dt, letters[k]) for k in range(P + L)]
                word = LassoWord(tuple(ent[:P]), tuple(ent[P:P + L]), L * runs.dt)
            else:
                word, kept = sampled_word(plan_runs.words[i], letters, runs.dt)
            row.append(word)
            ok = evaluate(formulas[i], word)
            checks.append(Check(s_, a, 0, "formula", ok, None,
                                "" if ok else f"the sampled service word does not satisfy {runs.formulas[i]}"))
        words.append(tuple(row))
    return SimulationReport(scenario.name, names, v_max, scenario.dt, runs, ctrl, labels, t, x, v_norm, x_k_arr,
                            tuple(words), tuple(checks), time.perf_counter() - t_start, tuple(notes),
                            {"method": "DOP853", "rtol": rtol, "atol": atol, "nfev": nfev, "grid": grid},
                            plan_positions=P, loop_physical=physical, planned_steps=plan_runs.planned_steps)
