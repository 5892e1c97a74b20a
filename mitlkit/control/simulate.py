"""Closed-loop simulation of the coupled system under a lifted plan and its checks.

Public interface (stable; `mitlkit plan --simulate` calls it)::

    report = simulate_plan(scenario, plan, samples=0, periods=3)   # -> SimulationReport (never raises on a failed check)

`plan` is the plan JSON written by `mitlkit plan` (a dict, or a path to the file) or the planner's
`Plan`, read by `synthesis.plan_json.read_plan`. Keyword options: `periods` (cycle periods
simulated after a cycle plan's prefix), `seed` (random initial points), `abstraction` (reuse
one), `validate` (reject plans whose moves are not product-WTS transitions with an InputError;
False simulates them anyway so the checks show what goes wrong), `grid` (input-check points per
step), `rtol`/`atol` (solve_ivp).

The simulation has three stages, one function each:

* `integrate` — all agents together, ẋ_i = −Σ_{j∈N(i)} (x_i − x_j) + v_i, with scipy `solve_ivp`
  (DOP853), restarted at every kδt with the step's feedback laws (each uses the actual neighbour
  states along the solution);
* the checks, per initial point ("sample") and agent: `check_steps` (at every kδt: `cell` — x_i(kδt)
  in the planned cell; `target` — x_i(kδt) equals the law's end point y; `input` — ||v_i(t)|| ≤
  v_max on the step's grid: under the laws x(t) is affine on a step, so ||v_i(t)|| is convex and
  peaks at a step end, which the grid contains), `check_periodic` (cycle plans: the states repeat
  from one period to the next) and `check_formulas` (the sampled service word Λ_i(x_i(kδt)) as a
  lasso satisfies φ_i by `mitlkit.logic.semantics.evaluate`);
* the `SimulationReport` (mitlkit.control.report).

A cycle plan (prefix k0, cycle of c steps) is simulated for k0 + K·c steps. Every law's end point y
depends only on the move l(k) → l(k+1), not on the start point, so the states at kδt are periodic
with period c from position k0 + 1 on: the sampled word with prefix = positions 0..k0 and loop =
positions k0+1..k0+c (shift cδt) is the exact infinite sampled word, and `periodic` confirms the
repetition over the K periods. A horizon-closure plan is simulated over its listed moves only; its
sampled word keeps the planned word's split and repeats the last sampled letter, as the planned
word repeats its last letter.

With `samples=K > 0` the simulation also starts from the 2^n corners of the initial cells (all
agents at the same corner pattern) and from K points drawn uniformly in the initial cells.
"""
from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Sequence

import numpy as np
from scipy.integrate import solve_ivp

from ..abstraction.law import box_margin
from ..errors import InputError
from ..logic.parser import parse
from ..logic.semantics import evaluate
from ..logic.words import LassoWord
from ..scenario import Scenario
from .clearance import check_team
from .feedback import PlanController, lift_plan
from .report import Check, SimulationReport
from ..synthesis.result import Plan
from .runs import load_plan, validate_transitions


@dataclass(frozen=True, eq=False)
class Trajectories:
    """Integrated closed-loop states: `t` (T,), `x` (S, T, N, n), `v_norm` (S, T, N), `x_k` (S, K+1, N, n),
    `input_max` (K, S, N) the largest ||v_i|| of each step, `nfev` the right-hand-side evaluations."""

    t: np.ndarray
    x: np.ndarray
    v_norm: np.ndarray
    x_k: np.ndarray
    input_max: np.ndarray
    nfev: int


def services_at(scenario: Scenario, i: int, point) -> frozenset[str]:
    """Λ_i(x): agent i's services whose region contains the point (`Region.contains`, closed boxes)."""
    return frozenset(s for s in scenario.agents[i].services if scenario.region(s).contains(point))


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


# -- integrate ---------------------------------------------------------------------------------
def integrate(ctrl: PlanController, X0: np.ndarray, laplacian: np.ndarray, dt: float, grid: int = 20,
              rtol: float = 1e-10, atol: float = 1e-12) -> Trajectories:
    """Integrate the coupled system under `ctrl` from the initial states X0 (S, N, n), step by step."""
    S, N, n = X0.shape
    K = ctrl.steps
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
            return (-np.einsum("ij,sjk->sik", laplacian, x) + V(t, x)).ravel()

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
    return Trajectories(np.concatenate(ts), np.concatenate(xs).transpose(1, 0, 2, 3),
                        np.concatenate(vs).transpose(1, 0, 2), np.stack(x_k).transpose(1, 0, 2, 3), input_max, nfev)


# -- check -------------------------------------------------------------------------------------
def check_steps(ab, plan: Plan, ctrl: PlanController, traj: Trajectories, speeds: Sequence[float]) -> list[Check]:
    """At every kδt of every sample and agent: planned cell, the law's end point, and ||v_i|| ≤ v_max_i
    (`speeds[i]`, the agent's own bound)."""
    checks: list[Check] = []
    dt = float(plan.dt)
    tol_cell = 1e-9 * max(1.0, float(np.max(np.abs(ab.cells.upper))))
    S, K = traj.x_k.shape[0], ctrl.steps
    cells = [plan.cells_at(k) for k in range(K + 1)]
    for s in range(S):
        for i, a in enumerate(ag.name for ag in plan.agents):
            for k in range(K + 1):
                cell = cells[k][i]
                p = traj.x_k[s, k, i]
                m = box_margin(p, *ab.cells.box(cell))
                checks.append(Check(s, a, k, "cell", m >= -tol_cell, m, "" if m >= -tol_cell else
                                    f"x = {np.round(p, 6).tolist()} lies outside planned cell {cell} "
                                    f"(in cell {int(ab.cells.locate(p)[0])})"))
                if k == 0:
                    continue
                law = ctrl.law(i, k - 1)
                err = float(np.linalg.norm(p - law.y))
                ok = err <= 1e-7 * max(1.0, float(np.linalg.norm(law.y)))
                checks.append(Check(s, a, k, "target", ok, -err, "" if ok else
                                    f"x = {np.round(p, 9).tolist()} misses the law's end point "
                                    f"y = {np.round(law.y, 9).tolist()} by {err:.3g}"))
                peak, v_max = float(traj.input_max[k - 1, s, i]), float(speeds[i])
                ok = v_max - peak >= -1e-9 * v_max
                checks.append(Check(s, a, k - 1, "input", ok, v_max - peak, "" if ok else
                                    f"max ||v|| = {peak:.6g} exceeds v_max = {v_max:g} on "
                                    f"[{(k - 1) * dt:g}, {k * dt:g}]"))
    return checks


def check_periodic(plan: Plan, traj: Trajectories) -> list[Check]:
    """Real cycles: x(kδt) = x((k−c)δt) for every simulated k ≥ k0 + 1 + c (one check per sample and agent)."""
    loop = plan.found_loop
    k0, c = loop.start, loop.length
    K = traj.x_k.shape[1] - 1
    ks = np.arange(k0 + 1 + c, K + 1)
    if not loop.real or not len(ks):
        return []
    checks = []
    for s in range(traj.x_k.shape[0]):
        for i, a in enumerate(ag.name for ag in plan.agents):
            cur, prev = traj.x_k[s, ks, i], traj.x_k[s, ks - c, i]
            err = np.linalg.norm(cur - prev, axis=-1)
            j = int(np.argmax(err))
            ok = bool(np.all(err <= 1e-7 * np.maximum(1.0, np.linalg.norm(prev, axis=-1))))
            checks.append(Check(s, a, int(ks[j]), "periodic", ok, -float(err[j]), "" if ok else
                                f"the state at step {int(ks[j])} differs from the one a period ({c} step(s)) "
                                f"earlier by {float(err[j]):.3g}: the closed loop does not repeat the cycle"))
    return checks


def sampled_words(scenario: Scenario, plan: Plan, traj: Trajectories, sample: int) -> tuple[LassoWord, ...]:
    """Each agent's sampled service word of one sample, as a lasso (see the module doc)."""
    K = traj.x_k.shape[1] - 1
    out = []
    for i, agent in enumerate(plan.agents):
        letters = [services_at(scenario, i, traj.x_k[sample, k, i]) for k in range(K + 1)]
        out.append(_lasso(plan, letters, agent.word))
    return tuple(out)


def sampled_team_word(scenario: Scenario, plan: Plan, x_k: np.ndarray) -> LassoWord:
    """One sample's team word: `a.r` at kδt where agent a's state lies in region r (x_k: (K+1, N, n))."""
    team = scenario.team
    assert team is not None
    letters = [frozenset(p for p, a, r in team.propositions if scenario.region(r).contains(x_k[k, a]))
               for k in range(x_k.shape[0])]
    return _lasso(plan, letters, plan.team.word if plan.team is not None else None)


def _lasso(plan: Plan, letters: list[frozenset], planned: LassoWord | None) -> LassoWord:
    """The sampled lasso word of letters at kδt (module doc): a real cycle's exact word, or a horizon
    closure's (the planned word's split)."""
    dt = plan.dt
    loop = plan.found_loop
    if loop.real or planned is None:
        k0, c = loop.start, loop.length
        ent = [(k * dt, letters[k]) for k in range(k0 + 1 + c)]
        return LassoWord(tuple(ent[:k0 + 1]), tuple(ent[k0 + 1:]), c * dt)
    return closure_word(planned, letters)


def closure_word(planned: LassoWord, letters: list[frozenset]) -> LassoWord:
    """A horizon closure's sampled word: the planned word's prefix/loop split, times and shift, the
    positions beyond the sampled letters repeating the last sampled letter (as the planner's do)."""
    m, n = len(planned.prefix), len(planned.loop)

    def letter(j: int) -> frozenset:
        return letters[j] if j < len(letters) else letters[-1]

    prefix = tuple((planned.time(j), letter(j)) for j in range(m))
    loop = tuple((planned.time(m + r), letter(m + r)) for r in range(n))
    return LassoWord(prefix, loop, planned.shift)


def check_formulas(plan: Plan, words: list[tuple[LassoWord, ...]]) -> list[Check]:
    """Each sample's sampled lasso word of each agent against φ_i (the reference semantics)."""
    formulas = [parse(a.formula) for a in plan.agents]
    return [Check(s, a.name, 0, "formula", ok, None, "" if ok else
                  f"the sampled service word does not satisfy {a.formula}")
            for s, row in enumerate(words) for i, a in enumerate(plan.agents)
            for ok in [evaluate(formulas[i], row[i])]]


# -- report ------------------------------------------------------------------------------------
def _notes(plan: Plan, periods: int) -> tuple[str, ...]:
    loop = plan.found_loop
    if loop.real:
        extra = ("; with a single period there is no repetition to compare" if periods < 2 else "")
        return (f"loop: {loop.kind}, the cycle's {loop.length} move(s) (wrap-around included) are product-WTS "
                f"transitions; simulated {periods} period(s): the laws' end points depend only on the moves, so "
                f"from step {loop.start + 1} on the states repeat every period and the checked words are the "
                f"exact infinite sampled words{extra}",)
    return (f"loop: horizon closure, the steps after position {loop.positions - 1} are not product-WTS "
            f"transitions: the system is checked up to {(loop.positions - 1) * plan.dt}; later positions of "
            f"the word repeat the last sampled letter",)


def simulate_plan(scenario: Scenario, plan: Any, samples: int = 0, *, periods: int = 3, seed: int = 0,
                  abstraction=None, source: str = "plan", validate: bool = True, grid: int = 20,
                  rtol: float = 1e-10, atol: float = 1e-12) -> SimulationReport:
    """Lift `plan` to feedback laws, simulate the coupled system and check it (see the module doc).

    Raises
    ------
    InputError
        A plan that does not match the scenario, `periods` < 1, or (with `validate`) a move that is
        not a product-WTS transition (for real cycles, the wrap-around included).
    """
    from ..abstraction.abstraction import Abstraction

    if isinstance(periods, bool) or not isinstance(periods, int) or periods < 1:
        raise InputError("periods", f"must be a positive integer, got {periods!r}")
    t_start = time.perf_counter()
    ab = abstraction if abstraction is not None else Abstraction(scenario)
    if isinstance(plan, (str, Path)):
        source = str(plan)
    plan = load_plan(scenario, plan, ab, source)
    if validate:
        validate_transitions(ab, plan, source)
    loop = plan.loop
    steps = loop.start + periods * loop.length if loop.real else loop.positions - 1
    ctrl = lift_plan(ab, plan, steps)
    X0, labels = initial_points(ab, scenario, samples, seed)
    traj = integrate(ctrl, X0, ab.graph.laplacian, float(scenario.dt), grid, rtol, atol)
    checks = check_steps(ab, plan, ctrl, traj, scenario.speeds) + check_periodic(plan, traj)
    words = [sampled_words(scenario, plan, traj, s) for s in range(len(labels))]
    checks += check_formulas(plan, words)
    names = tuple(a.name for a in plan.agents)
    team_checks, min_sep, min_clear, closest, team_words = check_team(
        scenario, names, traj.t, traj.x, traj.x_k, lambda xk: sampled_team_word(scenario, plan, xk))
    checks += team_checks
    return SimulationReport(scenario.name, names, scenario.speeds, scenario.dt, plan,
                            ctrl, labels, traj.t, traj.x, traj.v_norm, traj.x_k, tuple(words), tuple(checks),
                            time.perf_counter() - t_start, periods if loop.real else 0,
                            _notes(plan, periods),
                            {"method": "DOP853", "rtol": rtol, "atol": atol, "nfev": traj.nfev, "grid": grid},
                            team_words, min_sep, min_clear, closest)
